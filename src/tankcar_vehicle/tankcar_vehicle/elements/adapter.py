"""Axle-box adapter to side frame (SPEC 2.5): no primary springs.

Points on the side frame's pedestal against planes of the adapter (fixed in the wheelset
frame, which does not spin, so the adapter belongs to it):
- four corners of the crown pad (length x width) on the adapter top (normal +z);
- two longitudinal stops (pedestal jaws, front and rear) with the longitudinal clearance;
- two lateral stops (thrust lugs, inside and outside) with the lateral clearance.
Friction of Table 2.3 (axle box - side frame) on all of them.
"""

from __future__ import annotations

import numpy as np

from .contact import ContactPairParameters, ContactSet


def add_adapter_contacts(
    contacts: ContactSet,
    name: str,
    side_frame: int,
    wheelset: int,
    side_frame_centre,
    wheelset_centre,
    crown_centre,
    pad_length: float,
    pad_width: float,
    clearance_x: float,
    clearance_y: float,
    pair: ContactPairParameters,
    crown_pair: ContactPairParameters | None = None,
) -> None:
    """``pair``: the stops' parameters (and the crown points' unless ``crown_pair``)."""
    crown_pair = pair if crown_pair is None else crown_pair
    half_l, half_w = 0.5 * pad_length, 0.5 * pad_width
    k = 0
    for dx in (-half_l, half_l):
        for dy in (-half_w, half_w):
            p = crown_centre + np.array([dx, dy, 0.0])
            k += 1
            contacts.add(
                f"adapter/{name}",
                side_frame,
                p - side_frame_centre,
                wheelset,
                p - wheelset_centre,
                [0.0, 0.0, 1.0],
                crown_pair,
                label=f"{name}/crown{k}",
            )
    stop_depth = np.array([0.0, 0.0, -0.5 * half_l])  # stops below the crown
    for axis, half, clearance, tag in (
        (0, half_l, clearance_x, "x"),
        (1, half_w, clearance_y, "y"),
    ):
        for sign in (1.0, -1.0):
            direction = np.zeros(3)
            direction[axis] = sign
            jaw = crown_centre + stop_depth + (half + clearance) * direction
            face = crown_centre + stop_depth + half * direction
            # the jaw (side frame) touches the adapter face once it has moved back by the
            # clearance: plane normal +direction, jaw point clearance outside it.
            contacts.add(
                f"adapter/{name}",
                side_frame,
                jaw - side_frame_centre,
                wheelset,
                face - wheelset_centre,
                direction,
                pair,
                label=f"{name}/stop{tag}{'+' if sign > 0 else '-'}",
            )
