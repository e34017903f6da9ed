"""``scripts/cram_corpus.py``'s Lisp scanner: which designator forms of a Lisp file it extracts
(a hand-written Lisp file; CRAM's own files stay outside the repository)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

LISP = r"""
(in-package :demo)
;; (desig:an action (type commented-out))
#| (an action (type in-a-block-comment)) #| nested |# |#
(defun go-there (?pose)
  (exe:perform (desig:an action (type going)
                 (target (desig:a location (pose ?pose))))))   ; nested location: one form
(defmacro template (x)
  `(desig:a motion (type quasi-quoted) (goal ,x)))
(defun unquoted (y)
  `(list ,(an object (type evaluated-inside-quasi-quotation)) ,y))
#+nil (an action (type feature-nil))
#+sbcl (a motion (type feature-sbcl))
#-(and) (an action (type feature-and-off))
(format t "(an action (type in-a-string))" #\( #\))
(let ((?loc (desig:a location (on "counter")))) ?loc)
(|AN| action (type bar-symbol))
'(the object (type quoted))
(a thing (type not-a-kind))
"""


@pytest.fixture(scope="module")
def corpus():
    spec = importlib.util.spec_from_file_location(
        "cram_corpus_script", ROOT / "scripts" / "cram_corpus.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["cram_corpus_script"] = module
    sys.path.insert(0, str(ROOT / "scripts"))  # its sibling _lisp_scanner, as when it is run
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(ROOT / "scripts"))
    return module


def test_outermost_forms_outside_comments_and_quasi_quotation(corpus):
    texts = [LISP[start:end] for start, end in corpus.LispScanner(LISP).scan()]
    assert texts == [
        "(desig:an action (type going)\n                 (target (desig:a location (pose ?pose))))",
        "(an object (type evaluated-inside-quasi-quotation))",
        "(a motion (type feature-sbcl))",
        '(desig:a location (on "counter"))',
        "(|AN| action (type bar-symbol))",
        "(the object (type quoted))",
    ]


def test_feature_expressions(corpus):
    assert corpus.feature_holds("sbcl") and corpus.feature_holds("(or ccl sbcl)")
    assert not corpus.feature_holds("nil") and not corpus.feature_holds("(or)")
    assert corpus.feature_holds("(and)") and corpus.feature_holds("(not allegro)")


def test_extract_writes_one_json_line_per_form(corpus, tmp_path):
    source = tmp_path / "cram" / "src"
    source.mkdir(parents=True)
    (source / "demo.lisp").write_text(LISP)
    (source / "notes.txt").write_text("(an action (type not-lisp-file))")
    count = corpus.extract(tmp_path / "cram", tmp_path / "out")
    lines = (tmp_path / "out" / "forms.jsonl").read_text().splitlines()
    assert count == len(lines) == 6
    first = json.loads(lines[0])
    assert (first["file"], first["line"]) == ("src/demo.lisp", 6)
    assert first["column"] == 16
