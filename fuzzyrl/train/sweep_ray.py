"""The Ray backend of :mod:`fuzzyrl.train.sweep`: the trials as a Ray Tune function trainable.

Ray is an optional extra (``pip install fuzzyrl[ray]``); this module is the only one that imports
it, and only when a sweep runs on the ``ray`` backend.

Each Tune trial runs :func:`fuzzyrl.train.trials.run_trial` — the same function as the local
backend, writing the same run folder and ``result.json`` — and reports the trial's final metrics
to Tune with ``ray.tune.report`` (the function-trainable API of Ray ≥ 2.41). The sweep's
aggregate is then built from the ``result.json`` files, not from Tune's results, so both backends
give identical files. Tune's own records go to ``OUT/ray/``.

Without an address a local Ray instance is started with ``workers`` CPUs (no dashboard, workers'
output not forwarded, Ray's logging at ERROR level, Tune's console output silent: a trial's
failure is its progress line, its traceback is in Tune's records) and shut down at the end; with
one, the sweep joins that running cluster and runs at most ``workers`` trials at a time (as many
as the cluster fits when not given). On a cluster of several machines every node needs fuzzyrl
installed, and the experiment (with the files it names) and the sweep's ``out`` folder must be
on a file system they all share, at the same paths (the trials read the experiment, write their
run folders, and the sweep reads those back); a trial whose ``result.json`` the driver cannot see
is reported as failed.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

from fuzzyrl.train.trials import BackendError, Trial, progress_line, run_trial

#: the oldest Ray whose Tune has ``tune.report`` and ``tune.RunConfig``.
MIN_RAY = (2, 41)

_NOT_SHARED = (
    "it finished on a node whose files this machine does not see: the sweep's out folder must be "
    "on a file system shared by every node of the cluster"
)


def _trainable(config: dict[str, Any]) -> None:
    """Tune's function trainable: run one trial, report its final metrics."""
    from ray import tune

    result = run_trial(Trial(**config["trial"]))
    tune.report(dict(result["metrics"]))


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise BackendError(
            "the ray backend needs Ray, which is not installed: pip install fuzzyrl[ray]"
        ) from None
    version = tuple(int(p) for p in ray.__version__.split(".")[:2] if p.isdigit())
    if version < MIN_RAY:
        raise BackendError(
            f"the ray backend needs Ray ≥ {'.'.join(map(str, MIN_RAY))}, found {ray.__version__}: "
            "pip install -U fuzzyrl[ray]"
        )
    return ray


def run_ray(
    trials: Sequence[Trial],
    workers: int | None,
    address: str | None,
    out: Path,
    log: Callable[[str], None],
) -> dict[str, str]:
    """Run ``trials`` as one Tune experiment; returns id → error of the trials that failed.

    Parameters
    ----------
    trials
        The unfinished trials.
    workers
        Trials run at the same time (and the CPUs of a local instance); None with an
        ``address``: as many as the cluster has CPUs for.
    address
        A running cluster to join (``ray.init(address=...)``); None starts a local instance.
    out
        The sweep's output folder (Tune's records go to ``out/ray``).
    log
        Where progress lines go.
    """
    ray = _import_ray()
    os.environ.setdefault("RAY_AIR_NEW_OUTPUT", "0")  # the legacy reporter honours verbose=0
    from ray import tune

    if address is None:
        ray.init(
            num_cpus=workers,
            include_dashboard=False,
            log_to_driver=False,
            logging_level=logging.ERROR,
        )
    else:
        try:
            ray.init(address=address, log_to_driver=False, logging_level=logging.ERROR)
        except ConnectionError as err:
            raise BackendError(f"cannot join the Ray cluster at {address}: {err}") from None
    by_id = {t.id: t for t in trials}
    total = len(trials)
    failed: dict[str, str] = {}

    class Progress(tune.Callback):  # type: ignore[misc, valid-type]
        """A progress line as each trial ends."""

        done = 0

        def _line(self, trial: Any, error: str | None) -> None:
            ours = by_id[trial.config["trial"]["id"]]
            if error is None and not ours.result_path.exists():
                error = _NOT_SHARED
            if error is not None:
                failed[ours.id] = error
            self.done += 1
            log(progress_line(self.done, total, ours, error))

        def on_trial_complete(self, iteration: int, trials: Any, trial: Any, **info: Any) -> None:
            self._line(trial, None)

        def on_trial_error(self, iteration: int, trials: Any, trial: Any, **info: Any) -> None:
            self._line(trial, _error_line(trial))

    tune_log = logging.getLogger("ray.tune")  # a failed trial is one progress line, not a traceback
    level = tune_log.level
    tune_log.setLevel(logging.CRITICAL)
    try:
        tune.Tuner(
            _trainable,
            param_space={"trial": tune.grid_search([asdict(t) for t in trials])},
            tune_config=tune.TuneConfig(
                max_concurrent_trials=workers,
                reuse_actors=True,
                trial_dirname_creator=lambda t: t.config["trial"]["id"],
            ),
            run_config=tune.RunConfig(
                name="tune",
                storage_path=str(out.resolve() / "ray"),
                verbose=0,
                failure_config=tune.FailureConfig(max_failures=0),
                callbacks=[Progress()],
            ),
        ).fit()
    finally:
        tune_log.setLevel(level)
        ray.shutdown()
    return failed


def _error_line(trial: Any) -> str:
    """The last non-empty line of a failed Tune trial's error file (the trial's own exception)."""
    path = getattr(trial, "error_file", None)
    text = Path(path).read_text(encoding="utf-8") if path and Path(path).exists() else ""
    lines = [line for line in text.splitlines() if line.strip()]
    return lines[-1] if lines else "failed (see Tune's records in OUT/ray)"
