"""Trials as Ray tasks (``symbolink evaluate --engine ray [--address ADDR]``).

Needs the optional extra ``pip install 'symbolink[cluster]'`` (the ``ray`` package) on the
driver and on every node. Without ``--address`` a private local Ray instance is started with
``jobs`` CPUs and stopped afterwards; with an address (``auto``, or ``ray://HOST:10001`` for a
Ray client, or ``HOST:6379`` from inside the cluster) the trials go to that cluster, which must
have symbolink installed at the same version. Each trial is one task; the shared setup (plan
steps, robot, scene, oven offsets, pose-based targets) is put into the object store once.
Results come back in task order, so they equal the local pool's trial for trial.
"""

from __future__ import annotations

import copyreg
import types
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from .protocol import EvaluationError
from .runner import TrialEngine, TrialResult, _Setup, run_trial


def _mapping_proxy(data: dict) -> types.MappingProxyType:
    return types.MappingProxyType(data)


def _reduce_mapping_proxy(proxy: types.MappingProxyType):
    return _mapping_proxy, (dict(proxy),)


# The scene's read-only mappings cross process boundaries as plain dicts re-wrapped on arrival.
copyreg.pickle(types.MappingProxyType, _reduce_mapping_proxy)


def _trial_task(setup: _Setup, task: tuple[int, int]) -> TrialResult:
    return run_trial(setup, task)


@dataclass(frozen=True)
class RayEngine(TrialEngine):
    """Run trials on Ray: a local instance of ``jobs`` CPUs, or the cluster at ``address``."""

    address: str | None = None
    jobs: int = 1

    def run(
        self,
        setup: _Setup,
        tasks: Sequence[tuple[int, int]],
        progress: Callable[[int, int], None] | None,
    ) -> list[TrialResult]:
        try:
            import ray
        except ImportError:
            raise EvaluationError(
                "--engine ray needs the 'ray' package: pip install 'symbolink[cluster]'"
            ) from None
        started = not ray.is_initialized()
        if started:
            options = {"include_dashboard": False, "log_to_driver": False}
            if self.address is None:
                options["num_cpus"] = self.jobs
            ray.init(address=self.address, **options)
        try:
            remote = ray.remote(num_cpus=1)(_trial_task)
            shared = ray.put(setup)
            pending = [remote.remote(shared, task) for task in tasks]
            results: list[TrialResult] = []
            for ref in pending:
                results.append(ray.get(ref))
                if progress:
                    progress(len(results), len(tasks))
            return results
        finally:
            if started:
                ray.shutdown()
