"""Mission items on the wire: MISSION_ITEM and MISSION_ITEM_INT ↔ :class:`MissionItem`.

The one place that packs and unpacks items, for the vehicle's mission service
and for the client the tools and tests use.  MISSION_ITEM_INT carries global
x, y as degrees × 1e7 and local ones as metres × 1e4 (:func:`sitl.core.wire.xy_scale`).
"""

from __future__ import annotations

from typing import Any, Iterable

from sitl.autopilot.mission.items import MissionItem
from sitl.core.wire import xy_scale
from sitl.mavlink.dialect import MAV


def item_from_message(m: Any, is_int: bool) -> MissionItem:
    """MISSION_ITEM(_INT) → MissionItem (degrees for global frames, metres for local)."""
    x, y = float(m.x), float(m.y)
    if is_int:
        k = xy_scale(m.frame)
        x, y = x / k, y / k
    return MissionItem(m.seq, m.frame, m.command, m.param1, m.param2, m.param3, m.param4, x, y, m.z,
                       m.current, m.autocontinue)


def item_to_message(item: MissionItem, target: tuple[int, int] = (0, 0), mission_type: int = 0,
                    as_int: bool = True, current: int | None = None) -> Any:
    """MissionItem → MISSION_ITEM_INT (default) or MISSION_ITEM for ``target`` (system, component)."""
    cur = item.current if current is None else current
    if as_int:
        k = xy_scale(item.frame)
        x, y = int(round(item.x * k)), int(round(item.y * k))
        return MAV.MAVLink_mission_item_int_message(
            target[0], target[1], item.seq, item.frame, item.command, cur, item.autocontinue,
            item.param1, item.param2, item.param3, item.param4, x, y, item.z, mission_type)
    return MAV.MAVLink_mission_item_message(
        target[0], target[1], item.seq, item.frame, item.command, cur, item.autocontinue,
        item.param1, item.param2, item.param3, item.param4, item.x, item.y, item.z, mission_type)


def items_to_messages(items: Iterable[MissionItem], mission_type: int = 0) -> list[Any]:
    """MissionItems → MISSION_ITEM_INT messages (targets are filled in when sent)."""
    return [item_to_message(i, mission_type=mission_type) for i in items]
