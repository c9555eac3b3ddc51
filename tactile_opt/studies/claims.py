"""Claims: how several runners share one results store without computing a case twice.

A runner takes the pending cases of its plan one at a time with :class:`Claimer`: each
``take`` claims, in one store transaction, the first pending case that no other live runner
holds and whose stored row is still the one this runner saw when its sweep began. A
:class:`Heartbeat` thread renews the runner's leases while its cases run, so a long case is
never taken over; a runner that dies stops renewing and its cases are taken over once the lease
runs out (at once on the same host, where a dead owner process is detected).
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path

from tactile_opt.studies.plan import Case
from tactile_opt.studies.store import Claim, ResultStore, RowMark

__all__ = ["Claimer", "Heartbeat", "new_owner"]

logger = logging.getLogger(__name__)


def new_owner() -> str:
    """A runner id unique to this sweep: ``host:pid:random``."""
    return f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:12]}"


class Claimer:
    """The pending cases of one sweep, claimed one at a time.

    Parameters
    ----------
    store : ResultStore
        The shared store.
    pending : sequence of Case
        The cases this sweep should run, in plan order.
    marks : mapping
        The stored row mark of each pending case when the sweep began (``None``: no row).
    owner : str
        This runner's id.
    lease_s : float
        Lease of a claim [s].

    Attributes
    ----------
    others : int
        Pending cases found stored by other runners during the sweep.
    """

    def __init__(
        self,
        store: ResultStore,
        pending: Sequence[Case],
        marks: Mapping[str, RowMark],
        owner: str,
        lease_s: float,
    ) -> None:
        self.store = store
        self.owner = owner
        self.lease_s = lease_s
        self._todo = list(pending)
        self._marks = dict(marks)
        self.others = 0
        self._waiting_logged = -1

    def claim_of(self, case: Case) -> Claim:
        """This runner's claim on ``case``."""
        return Claim(case.id, self.owner, self._marks.get(case.id))

    @property
    def held_elsewhere(self) -> int:
        """Pending cases that other runners hold (after the last :meth:`take` found none)."""
        return len(self._todo)

    def take(self) -> Case | None:
        """Claim the next pending case; ``None`` when every remaining one is held elsewhere
        (or none remains)."""
        keep: list[Case] = []
        got = None
        for i, case in enumerate(self._todo):
            state = self.store.claim(case, self.claim_of(case), lease_s=self.lease_s)
            if state == "claimed":
                got = case
                keep.extend(self._todo[i + 1 :])
                break
            if state == "resolved":
                self.others += 1
            else:  # held by another live runner: try again later
                keep.append(case)
        self._todo = keep
        if got is None and keep and self._waiting_logged != len(keep):
            self._waiting_logged = len(keep)
            logger.info("waiting for %d case(s) claimed by other runners", len(keep))
        return got

    def lost(self, case: Case) -> None:
        """Count a case this runner ran but another runner stored first."""
        self.others += 1
        logger.warning("case %s was stored by another runner first; result dropped", case.id)


class Heartbeat:
    """A daemon thread renewing ``owner``'s leases every ``lease_s / 3`` seconds (its own
    connection to the store at ``path``); use as a context manager."""

    def __init__(self, path: str | Path, owner: str, lease_s: float) -> None:
        self.path, self.owner, self.lease_s = Path(path), owner, lease_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="tactile-opt-leases", daemon=True)

    def _run(self) -> None:
        with ResultStore(self.path) as store:
            while not self._stop.wait(self.lease_s / 3.0):
                try:
                    store.renew(self.owner, self.lease_s)
                except Exception:  # a busy store: try again next beat (the lease has margin)
                    logger.warning("could not renew the leases of %s", self.owner, exc_info=True)

    def __enter__(self) -> Heartbeat:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
