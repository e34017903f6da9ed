"""The service's settings: environment variables with the prefix ``SYMBOLINK_``.

Nothing reads the environment at import time; :func:`get_settings` builds the settings once on
first call (tests pass their own :class:`Settings` to ``create_app`` instead).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, SecretStr, field_validator
from pydantic_settings import BaseSettings, NoDecode, SettingsConfigDict


class Settings(BaseSettings):
    """What an operator can set. Every field is read from ``SYMBOLINK_<FIELD>`` (upper case).

    Times are in [s], sizes in [bytes].
    """

    model_config = SettingsConfigDict(env_prefix="SYMBOLINK_", extra="ignore", frozen=True)

    # -- knowledge base -------------------------------------------------------------------------
    ontology: Path | None = Field(
        default=None, description="RDF/XML ontology to serve; unset = the bundled one."
    )
    cache_dir: Path | None = Field(
        default=None,
        description="Where compiled KB snapshots are cached; unset = ~/.cache/symbolink.",
    )
    use_cache: bool = Field(default=True, description="Reuse a cached snapshot of the same file.")
    reload_token: SecretStr | None = Field(
        default=None,
        description="Bearer token for POST /v1/kb/reload; unset = the endpoint is disabled.",
    )
    watch: bool = Field(default=False, description="Reload when the ontology file changes.")
    watch_interval: float = Field(
        default=1.0, gt=0, le=60, description="[s] between two looks at the ontology file."
    )

    # -- request limits -------------------------------------------------------------------------
    max_body_bytes: int = Field(
        default=262_144, ge=1024, description="[bytes] largest request body; larger gets 413."
    )
    max_plan_depth: int = Field(
        default=64, ge=4, le=512, description="Deepest parenthesis nesting of plan text."
    )
    max_instructions: int = Field(
        default=1024,
        ge=1,
        description="Most instructions of one plan, text or triples, counted over all steps "
        "(a triple named by two steps counts twice).",
    )
    max_plan_steps: int = Field(default=256, ge=1, description="Most steps of one plan.")
    max_step_members: int = Field(
        default=1024,
        ge=1,
        description="Most instructions of one step (explicit `steps` of triples hold at most 256).",
    )
    max_check_chains: int = Field(
        default=1024, ge=1, description="Most chains of one /v1/check request, all steps."
    )
    max_rank_work: int = Field(
        default=16_384,
        ge=1,
        description="Most (chain pair × sample) evaluations of the rank tests of one request.",
    )
    max_answer_bytes: int = Field(
        default=8 * 2**20, ge=4096, description="[bytes] largest answer; larger gets 422."
    )
    worker_threads: int = Field(
        default=4,
        ge=1,
        le=64,
        description="Threads that parse, translate, check and encode (the event loop only does "
        "I/O).",
    )
    max_queued: int = Field(
        default=64, ge=0, description="Requests waiting for a worker thread; more get 429."
    )
    translate_cache_size: int = Field(
        default=1024, ge=0, description="Entries of the (KB digest, body) → answer LRU; 0 = off."
    )

    # -- execution ------------------------------------------------------------------------------
    robots_dir: Path | None = Field(
        default=None,
        description="Folder robot URDFs of /v1/execute and /v1/check must be in; unset = the "
        "bundled robots folder.",
    )
    max_steps: int = Field(default=4, ge=1, description="Most steps one execution may run.")
    max_step_timeout: float = Field(
        default=60.0, gt=0, description="[s] simulated time one step may take at most."
    )
    max_sim_time: float = Field(
        default=240.0, gt=0, description="[s] simulated time one request may ask for in all."
    )
    min_dt: float = Field(default=0.001, gt=0, description="[s] smallest control period.")
    max_concurrent_executions: int = Field(
        default=1,
        ge=1,
        le=16,
        description="Executions (and rank tests) running at once per process, each in a worker "
        "process of its own.",
    )
    max_queued_executions: int = Field(
        default=4, ge=0, description="Executions waiting for a worker process; more get 429."
    )
    execution_workers: Literal["process", "thread"] = Field(
        default="process",
        description="Where executions and rank tests run: `process` (a worker process each, "
        "stopped at the wall-time bound or when the client hangs up) or `thread` (in this "
        "process, for embedding and tests: answered at the bound but not stopped).",
    )
    execution_wall_timeout: float = Field(
        default=30.0,
        gt=0,
        le=3600,
        description="[s] wall-clock time one execution or rank test may take; then it is "
        "stopped and answered 422 with how far it got.",
    )
    max_rank_samples: int = Field(
        default=256, ge=1, description="Most sampled configurations of one rank test."
    )
    preload_robot: bool = Field(
        default=False,
        description="Load the bundled robot and scene at start-up instead of on first use.",
    )

    freeze_gc: bool = Field(
        default=True,
        description="After each load, move the objects alive then out of the cyclic garbage "
        "collector's passes (gc.freeze): shorter pauses, better tail latency.",
    )

    # -- HTTP -----------------------------------------------------------------------------------
    max_header_bytes: int = Field(
        default=16_384,
        ge=1024,
        description="[bytes] longest request head (request line and headers); longer gets 431.",
    )
    header_timeout: float = Field(
        default=10.0,
        gt=0,
        description="[s] for a request head to arrive after the connection (or the request) "
        "began; then 408 and the connection is closed.",
    )
    body_timeout: float = Field(
        default=30.0,
        gt=0,
        description="[s] for a request body to arrive after its head; then 408 and close.",
    )
    max_connections: int = Field(
        default=1024, ge=1, description="Open connections per server process; more get 503."
    )
    cors_origins: Annotated[list[str], NoDecode] = Field(
        default_factory=list,
        description="Origins allowed by CORS (comma-separated or a JSON list); empty = CORS off.",
    )

    @field_validator("cors_origins", mode="before")
    @classmethod
    def _split_origins(cls, value: object) -> object:
        if isinstance(value, str):
            text = value.strip()
            if text.startswith("["):
                import json

                return json.loads(text)
            return [part.strip() for part in text.split(",") if part.strip()]
        return value

    @property
    def reload_enabled(self) -> bool:
        return self.reload_token is not None and bool(self.reload_token.get_secret_value())


@lru_cache(maxsize=1)
def get_settings() -> Settings:
    """The process' settings, read from the environment once."""
    return Settings()
