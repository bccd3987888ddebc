"""Grouping of the sensors' clouds into cycles by header stamp; free of ROS.

One rule for every consumer, so offline = online: the segmenter node drives
:class:`CloudGrouper` with its clock and timers; ``volmap segment-bag`` and the bag sources that
training and evaluation read drive the same grouper through :class:`StreamGrouper`, with the
bag's log time as the clock. Times are
integer nanoseconds: ``stamp_ns`` is a cloud's header stamp, ``now_ns`` the node's clock (ROS
time, simulated under ``use_sim_time``; the bag's log time offline).

Rules:

* A cloud joins the pending group whose first cloud's stamp (its anchor) lies within
  ``tolerance`` of its own stamp and that has no cloud of its sensor yet (the nearest anchor
  wins); otherwise it opens a new group.
* A group is ready when every sensor has delivered, or when ``timeout`` has passed on the clock
  since its first cloud arrived (then it carries the clouds that came and names the missing
  sensors), or when a newer group becomes ready first (it is emitted before that one, so the
  output stays in stamp order).
* Dropped and counted: a cloud whose stamp is not newer than the last emitted group's anchor plus
  ``tolerance`` (``late``: its cycle already ran, or it is out of order), a cloud more than
  ``max_age`` behind the newest stamp seen (``stale``), a second cloud of one sensor within one
  group (``duplicate``), a cloud of a sensor not in the rig (``unknown_sensor``).
* Time going backwards resets the state instead of wedging it: the clock jumping back (a replayed
  ``/clock`` that loops), or late/stale clouds from more than half of the recently active sensors
  in a row with no accepted cloud in between (a bag loop on the wall clock). Those clouds then
  start the new epoch, so nothing of the new epoch is lost; stragglers of the old epoch that
  arrive within ``timeout`` after the jump are dropped (``stale``) instead of opening old
  groups.
* A forward clock jump of more than ``max_age`` (the first ``/clock`` message) restarts the
  pending groups' timeouts instead of expiring them all at once.

The output stamp of a group is the earliest header stamp among its clouds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import time
from typing import Any, Sequence

from volmap_ros.stamps import NS_PER_S, seconds_to_ns

MAX_PENDING_GROUPS = 16
"""More pending groups than this (a clock that does not advance) emits the oldest."""

DROP_REASONS = ('late', 'stale', 'duplicate', 'unknown_sensor')


@dataclass
class Group:
    """One cycle's clouds.

    Attributes:
        anchor_ns: header stamp of the group's first cloud (the grouping reference).
        stamp_ns: earliest header stamp among its clouds: the output stamp.
        clouds: sensor name -> payload (whatever the caller added, e.g. transformed points).
        stamps_ns: sensor name -> header stamp of its cloud.
        first_arrival_ns: clock time at which its first cloud arrived (timeout reference).
        first_arrival_monotonic: ``time.monotonic()`` at that moment (latency reference).
        sensor_names: the rig's sensor names, in rig order.
        reason: why it was emitted: ``complete``, ``timeout``, ``superseded``, ``overflow`` or
            ``flush``.
    """

    anchor_ns: int
    stamp_ns: int
    first_arrival_ns: int
    first_arrival_monotonic: float
    sensor_names: tuple[str, ...]
    clouds: dict[str, Any] = field(default_factory=dict)
    stamps_ns: dict[str, int] = field(default_factory=dict)
    reason: str = ''

    @property
    def complete(self) -> bool:
        return len(self.clouds) == len(self.sensor_names)

    @property
    def missing(self) -> tuple[str, ...]:
        """Names of the rig's sensors without a cloud in this group, in rig order."""
        return tuple(name for name in self.sensor_names if name not in self.clouds)


@dataclass
class AddResult:
    """What :meth:`CloudGrouper.add` did with one cloud.

    Attributes:
        ready: groups to run now, oldest first (possibly empty).
        dropped: the drop reason (one of DROP_REASONS) or None when the cloud was accepted (or
            held as the possible start of a new epoch, see ``held``).
        held: the cloud is kept aside as a possible rewind (bag loop); it either starts the new
            epoch or is counted as dropped later.
        reset: the state was reset (time went backwards) while handling this cloud.
        released: (sensor, stamp_ns, reason) of earlier held clouds now dropped, because this
            accepted cloud shows that time did not go back (they were late or stale).
    """

    ready: list[Group] = field(default_factory=list)
    dropped: str | None = None
    held: bool = False
    reset: bool = False
    released: list[tuple[str, int, str]] = field(default_factory=list)


@dataclass
class _Held:
    sensor: str
    stamp_ns: int
    payload: Any
    monotonic: float
    reason: str


class CloudGrouper:
    """Groups clouds of the rig's sensors by stamp; see the module docstring for the rules."""

    def __init__(self, sensor_names: Sequence[str], tolerance: float, timeout: float,
                 max_age: float) -> None:
        if not sensor_names:
            raise ValueError('sensor_names: need at least one sensor')
        if len(set(sensor_names)) != len(sensor_names):
            raise ValueError(f'sensor_names: duplicate names in {list(sensor_names)}')
        if tolerance <= 0.0 or timeout <= 0.0 or max_age <= 0.0:
            raise ValueError('tolerance, timeout and max_age must be > 0')
        self.sensor_names = tuple(sensor_names)
        self.tolerance_ns = seconds_to_ns(tolerance)
        self.timeout_ns = seconds_to_ns(timeout)
        self.max_age_ns = seconds_to_ns(max_age)
        self.counters: dict[str, int] = {}
        self._pending: list[Group] = []
        self._held: dict[str, _Held] = {}
        self._last_emitted_anchor: int | None = None
        self._newest_stamp: int | None = None
        self._last_stamps: dict[str, int] = {}
        self._last_now: int | None = None
        self._guard: tuple[int, int] | None = None
        self.last_reset_reason = ''
        self._clear_counters()

    @classmethod
    def from_config(cls, config: Any) -> 'CloudGrouper':
        """From a :class:`volmap_ros.config.VolMapConfig` (its sensors and ``sync`` section)."""
        return cls(config.sensor_names, config.sync.tolerance, config.sync.timeout,
                   config.sync.max_age)

    def _clear_counters(self) -> None:
        self.counters = {'received': 0, 'accepted': 0, 'groups': 0, 'complete': 0,
                         'partial': 0, 'resets': 0, 'discarded_pending': 0,
                         **{f'dropped_{reason}': 0 for reason in DROP_REASONS}}

    # ------------------------------------------------------------------ state

    @property
    def pending(self) -> tuple[Group, ...]:
        """The groups still waiting, oldest anchor first."""
        return tuple(self._pending)

    def reset(self, reason: str = 'requested') -> None:
        """Forget pending groups and the stamp history (the counters stay)."""
        self.last_reset_reason = reason
        self.counters['discarded_pending'] += len(self._pending)
        self._pending.clear()
        self._held.clear()
        self._last_emitted_anchor = None
        self._newest_stamp = None
        self._last_stamps.clear()
        self._last_now = None
        self._guard = None
        self.counters['resets'] += 1

    def next_deadline_ns(self) -> int | None:
        """Clock time at which the oldest pending group times out (None if nothing waits)."""
        if not self._pending:
            return None
        return min(g.first_arrival_ns for g in self._pending) + self.timeout_ns

    @property
    def last_clock_ns(self) -> int | None:
        """The latest clock time seen by :meth:`add` or :meth:`poll` (None after a reset)."""
        return self._last_now

    def _observe_clock(self, now_ns: int) -> tuple[bool, list[Group]]:
        """Track the clock; (True, ready groups) when it jumped backwards and was reset."""
        last = self._last_now
        if last is not None and now_ns < last:
            held = sorted(self._held.values(), key=lambda h: h.stamp_ns)
            # stamps follow the (simulated) clock: the new epoch's are near it
            back_ns = last - now_ns
            return True, self._rewind(f'the clock went back {back_ns / NS_PER_S:.3f} s',
                                      now_ns + back_ns // 2, back_ns, now_ns, held)
        if last is not None and now_ns - last > self.max_age_ns:
            for group in self._pending:
                group.first_arrival_ns = now_ns
        self._last_now = now_ns
        return False, []

    def _rewind(self, reason: str, limit_ns: int | None, back_ns: int, now_ns: int,
                held: list[_Held]) -> list[Group]:
        """Reset for time that went back by ``back_ns``; the held clouds start the new epoch.

        For one ``timeout`` on the clock (at most half the jump) clouds stamped after
        ``limit_ns`` (half-way back) are dropped as ``stale``: stragglers of the old epoch that
        other topics overtook (at a bag loop the last frame's clouds may come just after the
        first new one), which would otherwise open groups of the old timeline.
        """
        self.reset(reason)
        if limit_ns is not None and back_ns > 0:
            self._guard = (limit_ns, now_ns + min(self.timeout_ns, back_ns // 2))
        return self._replay(held, now_ns)

    def _replay(self, held: list[_Held], now_ns: int) -> list[Group]:
        """After a reset: the held clouds (the new epoch's first) go in at ``now_ns``."""
        self._last_now = now_ns
        ready: list[Group] = []
        for item in held:
            ready.extend(self._insert(item.sensor, item.stamp_ns, item.payload, now_ns,
                                      item.monotonic) or [])
        return ready

    def _rewind_quorum(self) -> int:
        """Held clouds needed to call it a rewind: a majority of the recently active sensors."""
        newest = self._newest_stamp
        if newest is None:
            return 1
        active = sum(1 for stamp in self._last_stamps.values()
                     if stamp >= newest - self.max_age_ns)
        return max(1, active // 2 + 1)

    # ------------------------------------------------------------------ input

    def add(self, sensor: str, stamp_ns: int, payload: Any, now_ns: int,
            monotonic: float | None = None) -> AddResult:
        """Add one cloud of ``sensor`` with header stamp ``stamp_ns``, arrived at ``now_ns``.

        ``monotonic`` is the arrival time for the latency (default ``time.monotonic()``).
        Returns the groups that became ready and what happened to the cloud.
        """
        monotonic = time.monotonic() if monotonic is None else monotonic
        result = AddResult()
        self.counters['received'] += 1
        if sensor not in self.sensor_names:
            self.counters['dropped_unknown_sensor'] += 1
            result.dropped = 'unknown_sensor'
            return result
        result.reset, result.ready = self._observe_clock(now_ns)
        if self._guard is not None:
            limit, until = self._guard
            if now_ns >= until:
                self._guard = None
            elif stamp_ns > limit:
                self.counters['dropped_stale'] += 1
                result.dropped = 'stale'
                return result
        reason, rewind = self._classify(stamp_ns)
        if reason is not None and not rewind:
            self.counters[f'dropped_{reason}'] += 1
            result.dropped = reason
            return result
        if reason is not None:
            if sensor in self._held:
                self.counters[f'dropped_{self._held[sensor].reason}'] += 1
            self._held[sensor] = _Held(sensor, stamp_ns, payload, monotonic, reason)
            if len(self._held) >= self._rewind_quorum():
                held = sorted(self._held.values(), key=lambda h: h.stamp_ns)
                newest = self._newest_stamp or held[0].stamp_ns
                back_ns = newest - held[0].stamp_ns
                result.reset = True
                result.ready.extend(self._rewind(
                    f'{len(held)} sensors went back in time '
                    f'({", ".join(h.sensor for h in held)})', newest - back_ns // 2, back_ns,
                    now_ns, held))
            else:
                result.held = True
            return result
        if self._held:
            result.released = self._drop_held()
        ready = self._insert(sensor, stamp_ns, payload, now_ns, monotonic)
        if ready is None:
            result.dropped = 'duplicate'
            self.counters['dropped_duplicate'] += 1
        else:
            result.ready.extend(ready)
        return result

    def _classify(self, stamp_ns: int) -> tuple[str | None, bool]:
        """(``late``/``stale``/None, whether it may be the start of a rewind).

        A cloud within ``tolerance`` of the last cycle run is just late (a repeated or slow
        message); one older than that may be the first of a timeline that went back.
        """
        if self._newest_stamp is not None and stamp_ns < self._newest_stamp - self.max_age_ns:
            return 'stale', True
        anchor = self._last_emitted_anchor
        if anchor is not None and stamp_ns <= anchor + self.tolerance_ns:
            return 'late', stamp_ns < anchor - self.tolerance_ns
        return None, False

    def _drop_held(self) -> list[tuple[str, int, str]]:
        released = [(item.sensor, item.stamp_ns, item.reason) for item in self._held.values()]
        for item in self._held.values():
            self.counters[f'dropped_{item.reason}'] += 1
        self._held.clear()
        return released

    def _insert(self, sensor: str, stamp_ns: int, payload: Any, now_ns: int,
                monotonic: float) -> list[Group] | None:
        """Put an accepted cloud into its group; the ready groups, or None for a duplicate."""
        best: Group | None = None
        for group in self._pending:
            distance = abs(stamp_ns - group.anchor_ns)
            if distance <= self.tolerance_ns and (
                    best is None or distance < abs(stamp_ns - best.anchor_ns)):
                best = group
        if best is not None and sensor in best.clouds:
            alternatives = [g for g in self._pending if g is not best and sensor not in g.clouds
                            and abs(stamp_ns - g.anchor_ns) <= self.tolerance_ns]
            if not alternatives:
                return None
            best = min(alternatives, key=lambda g: abs(stamp_ns - g.anchor_ns))
        if best is None:
            best = Group(anchor_ns=stamp_ns, stamp_ns=stamp_ns, first_arrival_ns=now_ns,
                         first_arrival_monotonic=monotonic, sensor_names=self.sensor_names)
            self._pending.append(best)
            self._pending.sort(key=lambda g: g.anchor_ns)
        best.clouds[sensor] = payload
        best.stamps_ns[sensor] = stamp_ns
        best.stamp_ns = min(best.stamp_ns, stamp_ns)
        self.counters['accepted'] += 1
        self._last_stamps[sensor] = stamp_ns
        if self._newest_stamp is None or stamp_ns > self._newest_stamp:
            self._newest_stamp = stamp_ns
        ready: list[Group] = []
        if best.complete:
            ready = self._emit_through(best, 'complete')
        while len(self._pending) > MAX_PENDING_GROUPS:
            ready.extend(self._emit_through(self._pending[0], 'overflow'))
        return ready

    # ------------------------------------------------------------------ output

    def _emit(self, group: Group, reason: str) -> Group:
        self._pending.remove(group)
        group.reason = reason
        self._last_emitted_anchor = (group.anchor_ns if self._last_emitted_anchor is None
                                     else max(self._last_emitted_anchor, group.anchor_ns))
        self.counters['groups'] += 1
        self.counters['complete' if group.complete else 'partial'] += 1
        return group

    def _emit_through(self, group: Group, reason: str) -> list[Group]:
        """Emit every pending group older than ``group`` (superseded), then ``group``."""
        older = [g for g in self._pending if g.anchor_ns < group.anchor_ns]
        emitted = [self._emit(g, 'superseded') for g in older]
        emitted.append(self._emit(group, reason))
        return emitted

    def poll(self, now_ns: int) -> list[Group]:
        """Groups whose timeout has expired at clock time ``now_ns``, oldest first."""
        reset, ready = self._observe_clock(now_ns)
        if reset:
            return ready
        expired = [g for g in self._pending if now_ns - g.first_arrival_ns >= self.timeout_ns]
        for group in sorted(expired, key=lambda g: g.anchor_ns):
            if group in self._pending:
                ready.extend(self._emit_through(group, 'timeout'))
        return ready

    def flush(self) -> list[Group]:
        """Emit every pending group now (end of a bag), oldest first."""
        ready = [self._emit(g, 'flush') for g in list(self._pending)]
        self._drop_held()
        return ready


# --------------------------------------------------------------------------- offline

class StreamGrouper:
    """A :class:`CloudGrouper` run over a recorded stream, with its log time as the clock.

    It does what the node does when the same clouds arrive at their log times: a group runs when
    its last cloud arrives, or at its timeout deadline on the clock (polled before each later
    arrival, as the node's timer would), and what is pending at the end runs at its deadline.
    Every method returns (group, clock ns at which the node would run it), oldest first.
    """

    def __init__(self, grouper: CloudGrouper) -> None:
        self.grouper = grouper

    def due(self, now_ns: int) -> list[tuple[Group, int]]:
        """The groups whose timeout deadline is at or before ``now_ns``."""
        ready: list[tuple[Group, int]] = []
        deadline = self.grouper.next_deadline_ns()
        while deadline is not None and deadline <= now_ns:
            ready.extend((group, deadline) for group in self.grouper.poll(deadline))
            deadline = self.grouper.next_deadline_ns()
        return ready

    def add(self, sensor: str, stamp_ns: int, payload: Any, now_ns: int
            ) -> list[tuple[Group, int]]:
        """One cloud arriving at ``now_ns``: the groups due before it, then those it completes."""
        ready = self.due(now_ns)
        result = self.grouper.add(sensor, stamp_ns, payload, now_ns, monotonic=0.0)
        ready.extend((group, now_ns) for group in result.ready)
        return ready

    def finish(self) -> list[tuple[Group, int]]:
        """The end of the stream: every pending group at its deadline."""
        ready = self.due(2 ** 63 - 1)
        ready.extend((group, self.grouper.last_clock_ns or 0) for group in self.grouper.flush())
        return ready
