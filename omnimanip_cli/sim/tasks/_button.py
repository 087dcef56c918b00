"""A push button on its own fixed base, with a press-memory latch; shared by button tasks.

Layout (canonical frame: origin at the bottom centre of the base, +z up, round so symmetry "z"):

- root body ``<name>``: the housing, a fixed cylinder standing on the table (no free joint: a console
  does not slide when pressed; the world builder excludes its contacts with cap and latch);
- child ``<name>/cap``: the button cap on the slide joint ``<name>/cap/press`` (axis -z, so the joint
  value is the depression in metres, 0 = up, ``travel`` = bottomed out), a spring with a preload
  holds it up; site ``<name>/cap/top`` = the centre of the cap top, the point to press;
- child ``<name>/latch``: a hidden disc below the cap stem on the slide joint ``<name>/latch/slide``
  (axis -z, no spring, friction loss, gravity-compensated so it never creeps). The stem reaches it only past
  ``LATCH_GAP_FRACTION`` of the travel and pushes it down; it stays there when the cap springs back.
  That records in the simulator state how deep the button was ever pressed, so a predicate judged at
  the episode end can still tell whether a button was pressed during the episode.

``pressed_during_episode`` is the documented threshold: the cap went past ``PRESS_THRESHOLD`` (60 %)
of its travel, read from the latch (or from the cap itself while it is held down).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from omnimanip_cli.sim.objects import COLORS, STIFF_CONTACT, Body, Vec

if TYPE_CHECKING:
    from omnimanip_cli.sim.state import SimState

PRESS_THRESHOLD = 0.60  # fraction of the cap travel that counts as "pressed"
# The stem touches the latch at 55 % of the travel; a latch pushed by more than the remaining 5 %
# (0.5 mm, well above contact penetration) means the cap went past 60 %.
LATCH_GAP_FRACTION = 0.55


def build_button(
    name: str, scale: float, cap_rgba: Vec, base_rgba: Vec = COLORS["grey"]
) -> tuple[Body, dict[str, Any]]:
    """A button object; returns (root body, dimensions dict for scene params and predicates)."""
    base_r, base_h = 0.040 * scale, 0.030 * scale
    cap_r, cap_h = 0.022 * scale, 0.014 * scale
    travel = 0.010  # fixed: the threshold stays a clear physical depth at every scale
    stem_r = 0.008 * scale
    gap = LATCH_GAP_FRACTION * travel
    stiffness, preload = 300.0, 0.0015  # N/m, m: 0.45 N holds the ~13 g cap up, 3.5 N bottoms it out

    body = Body(name)
    body.cylinder("housing", base_r, base_h / 2.0, (0, 0, base_h / 2.0), rgba=base_rgba, density=2000.0)
    body.cylinder("collar", cap_r + 0.004, 0.002, (0, 0, base_h + 0.002), rgba=COLORS["dark"], density=2000.0)
    body.site("base_top", (0, 0, base_h))

    # the cap rest position: its bottom face ``travel`` above the collar, so bottoming out is flush
    cap_bottom = base_h + 0.004 + travel
    stem_len = 0.012 * scale
    # latch: a thin disc whose top lies ``gap`` below the stem's lower end (both inside the housing),
    # gravity-compensated: its weight would otherwise make it creep down through the joint damping
    # (~5 um/s even at 1 mg), faking a press over a long episode. (Built before the cap: body order.)
    latch_t = 0.002
    latch_top = cap_bottom - stem_len - gap
    latch = body.child("latch", pos=(0, 0, latch_top), gravcomp=1.0)
    latch.joint("slide", "slide", (0, 0, -1), (0.0, travel), damping=2.0, frictionloss=1.0)
    # stiff contact between stem and latch: little penetration, so the latch reads the cap's depth
    latch.cylinder("disc", stem_r, latch_t / 2.0, (0, 0, -latch_t / 2.0), rgba=COLORS["dark"], mass=0.002,
                   **STIFF_CONTACT)
    if latch_top - latch_t - travel < 0.002:
        raise ValueError(f"button {name!r}: the latch would leave the housing; taller base needed")

    cap = body.child("cap", pos=(0, 0, cap_bottom))
    cap.joint("press", "slide", (0, 0, -1), (0.0, travel),
              damping=0.5, stiffness=stiffness, springref=-preload)
    cap.cylinder("disc", cap_r, cap_h / 2.0, (0, 0, cap_h / 2.0), rgba=cap_rgba, density=600.0)
    cap.cylinder("stem", stem_r, stem_len / 2.0, (0, 0, -stem_len / 2.0), rgba=cap_rgba, density=600.0,
                 **STIFF_CONTACT)
    cap.site("top", (0, 0, cap_h))

    dims = {
        "base_radius": base_r, "base_height": base_h, "cap_radius": cap_r, "cap_height": cap_h,
        "travel": travel, "threshold": PRESS_THRESHOLD * travel, "height": cap_bottom + cap_h,
    }
    return body, dims


def press_depth(state: SimState, name: str) -> float:
    """How far the cap is down now (m)."""
    return state.joint_value(f"{name}/cap/press")


def latched_depth(state: SimState, name: str) -> float:
    """How far the latch was pushed (m): > 0 once the cap went past ``LATCH_GAP_FRACTION``."""
    return state.joint_value(f"{name}/latch/slide")


def pressed_during_episode(state: SimState, name: str, travel: float) -> bool:
    """The cap went past ``PRESS_THRESHOLD`` of ``travel`` at some time (latch) or is there now."""
    latch_detect = (PRESS_THRESHOLD - LATCH_GAP_FRACTION) * travel
    return latched_depth(state, name) > latch_detect or press_depth(state, name) > PRESS_THRESHOLD * travel
