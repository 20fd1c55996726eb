"""FootSee live: pad streams in, the controller against the wall clock, the avatar streamed out.

:func:`run_live` drives the online controller (:mod:`footsee.controller`) on
a pad source (:mod:`.sources`: a replay, the wire format over TCP, a serial
pad) and hands its 60 Hz frames to outputs (:mod:`.sinks`) at their due
times; :mod:`.schedule` holds the timing as pure functions, :mod:`.wire` and
:mod:`.serial_proto` the formats, :mod:`.server` the pad server and the
avatar stream's listener, :mod:`.inject` the injected faults, :mod:`.view`
the live view (imported on its own: it needs matplotlib). ``docs/live.md``
documents the formats and the timing.
"""

from .inject import FaultSpec
from .loop import LiveResult, raise_priority, run_live
from .schedule import LoopParams
from .sinks import AvatarStreamSink, BvhSink, SnapshotSink, TableSink
from .sources import PadFrame, PadSource, ReplaySource, SerialSource, TcpSource, open_source

__all__ = ["run_live", "LiveResult", "LoopParams", "raise_priority", "FaultSpec", "PadFrame", "PadSource",
           "ReplaySource", "TcpSource", "SerialSource", "open_source", "BvhSink", "TableSink", "AvatarStreamSink",
           "SnapshotSink"]
