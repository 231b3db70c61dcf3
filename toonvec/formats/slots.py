"""Lottie slots: the colours a person would want to change, carried by every Lottie toonvec writes.

lottie-spec 1.0's slots: a paint whose colour may be replaced at run time carries a ``sid``, and
the document a top-level ``slots`` object (slot id -> ``{"p": property}``) whose values are the
model's own colours (:mod:`.themes` decides which paint gets which slot). A player without
slots (rlottie) reads the colour beside the ``sid``; one with them (lottie-web, dotlottie-web)
reads the same colour from ``slots`` until a page or a dotLottie theme replaces it, so both draw
the same picture by default. Telegram's stickers (TGS) carry none: its format is a fixed subset.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .lottie_objects import Composition, Fill, Group, Static, Stroke, colour
from .plan import KeyframePlan
from .themes import SlotPlan, plan_slots


@dataclass(frozen=True, slots=True, kw_only=True)
class SlotColour:
    """A static colour that a slot may replace: its own value stays for players without slots."""

    animated: int = 0
    value: Any
    slot_id: str


@dataclass(frozen=True, slots=True, kw_only=True)
class SlotValue:
    """One entry of ``slots``: the property a slotted one takes (``p``)."""

    property: Static


@dataclass(frozen=True, slots=True, kw_only=True)
class SlottedComposition(Composition):
    """A composition with lottie-spec's top-level ``slots`` (slot id -> ``{"p": property}``)."""

    slots: Mapping[str, SlotValue]


def slot_plan(plan: KeyframePlan) -> SlotPlan:
    """The slots of the planned shapes, in painting order (gradient paints keep their colours)."""
    shapes = []
    for keys in plan.shapes:
        s = keys.track.shape
        stroke = s.stroke if s.stroke and s.stroke_width > 0 and s.stroke_gradient is None else None
        shapes.append((s.part, s.name, None if s.fill_gradient is not None else s.fill, stroke))
    return plan_slots(shapes)


def _slotted(item: Any, name: str, slots: SlotPlan) -> Any:
    """A shape group's item with its colour slotted, when its paint has a slot."""
    if isinstance(item, (Fill, Stroke)):
        slot_id = slots.paints.get((name, "fill" if isinstance(item, Fill) else "stroke"))
        if slot_id is not None:
            return dataclasses.replace(item, colour=SlotColour(value=item.colour.value, slot_id=slot_id))
    return item


def slotted(base: Composition, slots: SlotPlan) -> SlottedComposition:
    """``base`` with the slots' ``sid`` on their paints and the ``slots`` object."""
    layers = []
    for layer in base.layers:
        parts = []
        for part in layer.shapes:
            items = [dataclasses.replace(g, items=[_slotted(i, g.name, slots) for i in g.items])
                     if isinstance(g, Group) else g for g in part.items]
            parts.append(dataclasses.replace(part, items=items))
        layers.append(dataclasses.replace(layer, shapes=parts))
    fields = {f.name: getattr(base, f.name) for f in dataclasses.fields(base)}
    values = {s.id: SlotValue(property=colour(s.colour)) for s in slots.slots}
    return SlottedComposition(**{**fields, "layers": layers}, slots=values)
