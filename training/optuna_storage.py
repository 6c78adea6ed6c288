"""Optuna RDB storage for tuning studies shared by processes and machines: opening (with the
schema race of workers starting together retried), trial heartbeats, and stale trials.

A study lives in an RDB storage (SQLite file, PostgreSQL or MySQL URL), so it resumes and
several workers add trials to it. Workers ask and tell trials in batches (not through
study.optimize), so `Heartbeat` records the heartbeats of the trials a worker is evaluating from
a thread; a RUNNING trial whose heartbeat is older than GRACE_PERIODS x heartbeat belongs to a
dead worker: `optuna.storages.fail_stale_trials` marks it FAIL and queues a retry of it with
the same parameters (RetryHeartbeatStaleTrialCallback), so a killed worker loses no trial.
"""

import contextlib
import threading
import time
import warnings

import optuna

HEARTBEAT_S = 5
"""Seconds between the heartbeats a worker records for the trials it is evaluating."""
GRACE_PERIODS = 6
"""A RUNNING trial without a heartbeat for GRACE_PERIODS x heartbeat is stale (dead worker)."""
MAX_RETRIES = 3
"""Retries of a stale trial (same parameters) before it stays FAIL."""
STORAGE_ATTEMPTS = 5
"""Tries to open an RDB storage: workers starting together on a fresh database race to create
its schema (one gets IntegrityError on alembic_version, or 'database is locked'); the loser
retries once the winner's schema is in."""
COUNTED_STATES = (
    optuna.trial.TrialState.COMPLETE,
    optuna.trial.TrialState.RUNNING,
    optuna.trial.TrialState.WAITING,
)
"""The trials that count towards a study's total (done, being evaluated, queued retries)."""


@contextlib.contextmanager
def quiet_optuna():
    """Silence the warnings that are no news here: optuna's experimental-feature warnings
    (heartbeats, the retry callback, fail_stale_trials) and 'Heartbeat of storage is supposed
    to be used with Study.optimize' (Heartbeat records them itself)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Heartbeat of storage is supposed")
        warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
        yield


def make_storage(url: str, heartbeat: int = HEARTBEAT_S) -> optuna.storages.RDBStorage:
    """An RDB storage (SQLite file, PostgreSQL, MySQL URL) with heartbeats on."""
    from optuna.storages import RDBStorage, RetryHeartbeatStaleTrialCallback
    from sqlalchemy.exc import IntegrityError, OperationalError

    for attempt in range(STORAGE_ATTEMPTS):
        try:
            with quiet_optuna():
                return RDBStorage(
                    url,
                    heartbeat_interval=heartbeat,
                    grace_period=GRACE_PERIODS * heartbeat,
                    heartbeat_stale_trial_callback=RetryHeartbeatStaleTrialCallback(
                        max_retry=MAX_RETRIES
                    ),
                )
        except (IntegrityError, OperationalError):
            if attempt == STORAGE_ATTEMPTS - 1:
                raise
            time.sleep(0.2 * (attempt + 1))
    raise AssertionError("unreachable")


def check_storage_url(url: str, option: str = "--storage") -> None:
    """ValueError in one line when URL is not an RDB URL whose database driver is installed."""
    from sqlalchemy.engine import make_url
    from sqlalchemy.exc import ArgumentError, NoSuchModuleError

    try:
        make_url(url).get_dialect()
    except (ArgumentError, NoSuchModuleError, ValueError) as exc:
        raise ValueError(
            f"{option} '{url}' is not a usable database URL (e.g. "
            f"sqlite:///study.db, postgresql+psycopg2://user@host/db): "
            f"{str(exc).splitlines()[0]}"
        ) from None
    except ImportError as exc:
        raise ValueError(
            f"{option} '{url}': its database driver is not installed ({exc.name or exc})"
        ) from None


def sampler(seed: int) -> optuna.samplers.TPESampler:
    """The tuning sampler: TPE with a seed, a constant liar for the trials still running."""
    return optuna.samplers.TPESampler(seed=seed, constant_liar=True)


def sampler_label(seed: int) -> str:
    return f"TPESampler(seed={seed}, constant_liar=True)"


def open_study(name: str, url: str, seed: int, heartbeat: int = HEARTBEAT_S) -> optuna.Study:
    """Create or load the maximising study NAME in storage URL, with sampler(seed)."""
    return optuna.create_study(
        study_name=name,
        storage=make_storage(url, heartbeat),
        direction="maximize",
        load_if_exists=True,
        sampler=sampler(seed),
    )


def counted_trials(study: optuna.Study) -> int:
    """Trials that count towards the study's total (COUNTED_STATES)."""
    return len(study.get_trials(deepcopy=False, states=COUNTED_STATES))


def fail_stale_trials(study: optuna.Study) -> int:
    """Mark the study's RUNNING/WAITING trials FAIL (left by a killed run). Only safe while no
    other worker is running on the study. Returns how many were marked."""
    stale = study.get_trials(
        deepcopy=False, states=(optuna.trial.TrialState.RUNNING, optuna.trial.TrialState.WAITING)
    )
    for t in stale:
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
    return len(stale)


class Heartbeat:
    """Records a heartbeat for the trials this worker is evaluating, every `interval` s, from a
    thread (optuna does this itself only inside study.optimize; we ask and tell in batches)."""

    def __init__(self, storage, interval: float):
        self.storage, self.interval = storage, interval
        self.ids: set[int] = set()
        self.lock = threading.Lock()
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _beat(self):
        with self.lock:
            ids = list(self.ids)
        for trial_id in ids:
            try:
                self.storage.record_heartbeat(trial_id)
            except Exception:  # a finished trial, a transient database error: next beat
                pass

    def _run(self):
        while not self.stop.wait(self.interval):
            self._beat()

    def track(self, trial_ids):
        with self.lock:
            self.ids |= set(trial_ids)
        self._beat()

    def untrack(self, trial_ids):
        with self.lock:
            self.ids -= set(trial_ids)

    def close(self):
        self.stop.set()
