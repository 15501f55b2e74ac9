"""The text of the report: ``report.md`` and ``report.html`` built from the numbers of
:func:`paminsa_pin.report.run_report` (definitions, the parameter table, captions, maxima by
region) as one :class:`~paminsa_pin.document.Document`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .document import Block, Document, Figure, Heading, Page, Paragraph, Table
from .geometry import REGULAR_REGION
from .parameters import INERTIAS, LENGTHS, MASSES, PaminsaParameters
from .plots import ACTUATORS, UNITS


def fmt(v, digits: int = 6) -> str:
    """A number for the tables; round-off below 1e-12 (efforts, angles at symmetric poses) is 0."""
    return "0" if abs(v) < 1e-12 else f"{v:.{digits}g}"


def pct(ratio: float) -> str:
    """A ratio as a percentage (3 significant digits; tiny ones in scientific notation)."""
    return f"{100 * ratio:.3g} %" if ratio >= 1e-4 else f"{100 * ratio:.1e} %"


def _degrees(rad: float) -> str:
    return f"{np.degrees(rad):.4g}°"


def _pose(p) -> str:
    return f"x = {fmt(p[0], 4)} m, y = {fmt(p[1], 4)} m, θ = {_degrees(p[2])}, z = {fmt(p[3], 4)} m"


REGION_TEXT = (
    f"|x|, |y| ≤ {REGULAR_REGION[0][1]:g} m, |θ| ≤ {_degrees(REGULAR_REGION[2][1])}, "
    f"z ∈ [{REGULAR_REGION[3][0]:g}, {REGULAR_REGION[3][1]:g}] m"
)


@dataclass
class EngineSection:
    """What an optional engine adds to the report: its numbers (``report.json``), the blocks of
    its section, and curves drawn into the efforts figure (label → (t [s], (K, 4) array))."""

    summary: dict
    blocks: list[Block]
    efforts: dict = field(default_factory=dict)
    errors: dict = field(default_factory=dict)


#: what each map of the report shows
MAP_TITLES = {"as_given": "the machine as given", "balanced": "balanced with 3 × joint-7 counterweights",
               "without_counterweights": "the machine with its counterweights removed"}  # fmt: skip


# ---------------------------------------------------------------------------- the note
_PARAMETER_MEANING = {
    "k": ("–", "magnification of the pantographs"),
    "R_b": ("m", "radius of the circle of the three actuator axes (base)"),
    "R_pl": ("m", "radius of the platform's attachment points P6"),
    "l_B1": ("m", "B1, part of the M4 carriage (enters no formula)"),
    "l_B2": ("m", "B2, vertical on the actuator axis, joint 2 → joint 3"),
    "l_B3": ("m", "B3, full length 7 → 3 → 4 (l_B8 = l_B3)"),
    "l_B4": ("m", "B4, full length 9 → 4 → 5 (l_B7 = l_B4 / k)"),
    "l_B5": ("m", "B5, vertical, joint 5 → joint 6 on the platform"),
    "l_B10": ("m", "B10, the rotating link of M_k that carries the guide of slider 8"),
    "m_pl": ("kg", "platform"),
    "I_B2": ("kg·m²", "B2 about the vertical"),
    "I_B10": ("kg·m²", "B10 about the vertical"),
    "I_pl": ("kg·m²", "platform about the vertical"),
    "g": ("m/s²", "gravity, along −z"),
}


def _parameter_rows(params: PaminsaParameters) -> list[tuple[str, ...]]:
    rows: list[tuple[str, ...]] = []
    for name in ("k", *LENGTHS, *MASSES, *INERTIAS, "g"):
        if name in _PARAMETER_MEANING:
            unit, meaning = _PARAMETER_MEANING[name]
        elif name.startswith("m_B"):
            unit, meaning = "kg", f"bar B{name[3:]}"
        elif name.startswith("m"):
            unit, meaning = "kg", f"point mass of joint {name[1:]}"
        else:
            bar, axis = name[2:].rsplit("_", 1)
            about = "its own axis" if axis == "XX" else "transverse"
            unit, meaning = "kg·m²", f"{bar} about its centre of mass, {about}"
        rows.append((f"`{name}`", f"{getattr(params, name):.6g}", unit, meaning))
    rows += [("`l_B7` (derived)", f"{params.l_B7:.6g}", "m", "B7, 8 → 7, = l_B4 / k"),
             ("`l_B8` (derived)", f"{params.l_B8:.6g}", "m", "B8, 8 → 9, = l_B3")]  # fmt: skip
    return rows


def _definitions(n: dict) -> list[Block]:
    count, seed = n["check_poses"]["count"], n["check_poses"]["seed"]
    return [
        Heading("Definitions"),
        Paragraph(
            "**The machine.** The PAMINSA (Arakelian, Guégan, Briot, ASME IDETC 2005, DETC2005-84679) is a "
            "4-dof parallel manipulator: a platform hangs from three legs, each a pantograph of "
            "magnification k in a vertical plane that a rotating actuator turns about a vertical axis, and "
            "one vertical linear actuator lifts the three pantographs' inner ends together. World frame: "
            "origin at the centre of the base, z up, gravity along −z, z = 0 at the height of the joint-8 "
            "guides (the platform hangs below)."
        ),
        Paragraph(
            "**Pose** p = (x, y, θ, z): the platform centre (its centre of mass), m, and its rotation about "
            "the vertical, rad (degrees where marked °). **Actuated coordinates** q_a = (θ1, θ2, θ3, Z): θ_k "
            "the angle of rotating actuator M_k about +z (rad, 0 at H0), Z the height of the vertical "
            "actuator (m)."
        ),
        Paragraph(
            "**M1, M2, M3**: the rotating actuators of legs 1–3 (coordinates θ1, θ2, θ3; efforts are "
            "torques, N·m). **M4**: the vertical linear actuator shared by the three legs (coordinate Z; its "
            "effort is a force, N). Efforts follow M q̈ + h = τ: the torque/force the actuators apply along "
            "+q_a."
        ),
        Paragraph(
            "**H0** = (0, 0, 0, −0.3): the nominal (home) pose, x = y = 0 m, θ = 0°, z = −0.3 m. **S** = "
            "(0.05, −0.03, π/3, −0.3): the specification's second reference pose, "
            f"{_pose(n['inverse_geometry']['S']['pose'])}."
        ),
        Paragraph(
            "**τ_st**: the static efforts, the actuator efforts that hold the machine at rest at a pose "
            "against gravity, τ_st = ∂V/∂q_a along the closed loops (V the potential energy). They are "
            "computed here by Pinocchio (Jacobian-transpose map of the tree's gravity torques) and by the "
            "paper's own analytic model."
        ),
        Paragraph(
            f"**Regular test region**: {REGION_TEXT} (`geometry.REGULAR_REGION`); every pose of it is "
            f"reachable from H0. The {count} random poses of the checks are uniform draws of it (seed "
            f"{seed}) with the Jacobian's condition number ≤ 1e4. A maximum over random poses is a sample "
            "maximum: another sample gives another value, and the torques grow near z = −0.2 m, where a "
            "pantograph approaches folding."
        ),
        Paragraph(
            "**Balanced**: the legs load M1–M3 only through one coefficient of the potential energy (the "
            "paper's M_p2, eqs. (7)–(8)); a machine is statically balanced when M_p2 = 0, and then τ_st of "
            "M1–M3 vanishes at every pose and the M4 force is constant. Here a machine is reported balanced "
            f"when max |τ_st| of M1–M3 over the random poses is ≤ {n['round_off_Nm']:g} N·m (round-off)."
        ),
    ]


def _split(values, unit3: str, unit4: str) -> str:
    """Four actuator values as "a, b, c unit3; d unit4"."""
    return ", ".join(fmt(x) for x in values[:3]) + f" {unit3}; {fmt(values[3])} {unit4}"


def _statics_blocks(n: dict) -> list[Block]:
    rows: list[tuple[str, ...]] = []
    for name in ("H0", "S"):
        ig, st = n["inverse_geometry"][name], n["statics"][name]
        rows.append((name, _pose(ig["pose"]), _split(ig["q_a"], "rad", "m"),
                     _split(st["pinocchio"], "N·m", "N"), _split(st["paper"], "N·m", "N")))
    return [
        Heading("Inverse geometry and static efforts at H0 and S"),
        Table(("pose", "p = (x, y, θ, z)", "q_a = (θ1, θ2, θ3; Z)", "τ_st Pinocchio (M1, M2, M3; M4)",
               "τ_st paper's model (M1, M2, M3; M4)"), rows,
              caption="The closed-form inverse geometry and the static efforts of the machine as given, by "
                      "Pinocchio and by the paper's analytic model (eqs. (1)–(6))."),
    ]  # fmt: skip


def _balancing_blocks(n: dict, params: PaminsaParameters) -> list[Block]:
    g, region = n["as_given"], f"the {n['check_poses']['count']} random poses of the regular test region"
    cw = [c for c in params.counterweights if c is not None]
    cw_text = ("no counterweights" if not cw else
               "counterweights " + "; ".join(f"leg {i + 1}: {c.mass:.5g} kg at {c.location}"
                                             + (f", d = {c.d:g} m" if c.d else "")
                                             for i, c in enumerate(params.counterweights) if c is not None))
    blocks: list[Block] = [Heading("Static balancing (paper eqs. (7)–(8))")]
    if g["balanced"]:
        blocks.append(Paragraph(
            f"**The machine as given is balanced** ({cw_text}): over {region}, max |τ_st| of M1–M3 = "
            f"{g['max_abs_tau_M1_M3_Nm']:.1e} N·m (round-off) and the M4 force is constant, "
            f"{fmt(g['M4_force_range_N'][0])} N (spread {g['M4_force_spread_N']:.1e} N). Nothing is "
            "re-balanced."
        ))
    else:
        blocks.append(Paragraph(
            f"**The machine as given is not balanced** ({cw_text}): over {region}, max |τ_st| of M1, M2, "
            "M3 = " + ", ".join(f"{x:.4g}" for x in g["max_abs_tau_Nm"]) + " N·m; the M4 force ranges from "
            f"{fmt(g['M4_force_range_N'][0])} to {fmt(g['M4_force_range_N'][1])} N."
        ))
    if "without_counterweights" in n:
        w = n["without_counterweights"]
        blocks.append(Paragraph(
            "For comparison, with its counterweights removed: max |τ_st| of M1–M3 = "
            f"{w['max_abs_tau_M1_M3_Nm']:.4g} N·m, M4 force from {fmt(w['M4_force_range_N'][0])} to "
            f"{fmt(w['M4_force_range_N'][1])} N."
        ))
    rows: list[tuple[str, ...]] = []
    for b in n["balancing"].values():
        d = "—" if b["d_m"] is None else f"{b['d_m']:g}"
        if "error" in b:
            rows.append((b["option"], d, "not possible: " + b["error"], "", "", ""))
        else:
            rows.append((b["option"], d, fmt(b["mass_per_leg_kg"], 5), f"{b['max_abs_tau_M1_M3_Nm']:.1e}",
                         fmt(b["M4_force_range_N"][0]), f"{b['M4_force_spread_N']:.1e}"))
    base = "its counterweights replaced" if cw else "added to the machine"
    blocks += [
        Table(("option", "d [m]", "mass per leg [kg]", "max |τ_st| M1–M3 [N·m]", "M4 force [N]",
               "M4 spread [N]"), rows,
              caption=f"The balancing options, each one counterweight per leg ({base}; `pp.balance` never "
                      f"adds to existing counterweights), checked over {region}."),
        Paragraph("Columns: **option** where the counterweight sits — `joint7` a point mass at joint 7, `B3` "
                  "on bar B3 extended beyond joint 7 by **d**, `B8` on bar B8 extended beyond joint 8 by d; "
                  "**mass per leg** the counterweight of each leg; **max |τ_st| M1–M3** the largest static "
                  "torque of M1–M3 left (round-off when balanced); **M4 force** the static force of M4 (its "
                  "minimum); **M4 spread** the maximum minus the minimum of that force over the poses (0 to "
                  "round-off: constant)."),
    ]  # fmt: skip
    return blocks


def _maps_blocks(n: dict) -> list[Block]:
    maps = n["maps"]
    vmax = next(iter(maps.values()))["colour_bound_Nm"]
    res = n.get("map_resolution")
    region_map = ("the singularity-free workspace at θ = 60°, z = −0.3 m connected to the centre: the "
                  "grid x, y ∈ [−0.32, 0.32] m" + (f" ({res} × {res} points)" if res else "")
                  + " minus the poses beyond the black boundary — a type-II (parallel) singularity curve "
                  "where the static torques grow without bound; poses with the Jacobian's condition number "
                  "above 1e4 are left out")  # fmt: skip
    blocks: list[Block] = [Heading("Torque maps (paper Fig. 3)"),
                           Paragraph(f"Each map shows τ_st of M1, M2 and M3 over {region_map}.")]
    for label, m in maps.items():
        if m["round_off"]:
            scale = f"the same ±{vmax:.3g} N·m scale as the other map" if len(maps) > 1 else \
                f"a fixed ±{vmax:.3g} N·m scale"
            what = (f"All values are round-off (≤ {max(m['max_abs_tau_Nm']):.1e} N·m): the machine is "
                    f"balanced. Drawn on {scale}.")
        else:
            m1 = ", ".join(f"{x:.4g}" for x in m["extrema_Nm"][0])
            what = (f"Colour scale ±{vmax:.3g} N·m (the 90th percentile of |τ_st| over the map), clipped: "
                    "the arrows of the colour bar mark values beyond it; the true extrema inside the "
                    f"boundary are printed under each panel (min, max of M1: {m1} N·m).")
        caption = (f"Static input torques τ_st of M1–M3, {MAP_TITLES[label]}, at θ = 60°, z = −0.3 m, over "
                   f"the workspace inside the black boundary. {what}")
        blocks.append(Figure(f"fig3_{label}.png", caption, alt=f"torque maps, {label}"))
    rows = []
    for key, title in (("as_given", "as given"), ("without_counterweights", "counterweights removed")):
        if key in n:
            c = n[key]
            count = n["check_poses"]["count"]
            region = f"{title}: {count} random poses of the regular test region (all θ, z)"
            rows.append((region, *(f"{x:.4g}" for x in c["max_abs_tau_Nm"])))
    for label, m in maps.items():
        rows.append((f"{MAP_TITLES[label]}: map, whole workspace inside the boundary",
                     *(f"{x:.4g}" for x in m["max_abs_tau_Nm"])))
        rows.append((f"{MAP_TITLES[label]}: map, part with |x|, |y| ≤ {n['map_square_m']:g} m",
                     *(f"{x:.4g}" for x in m["max_abs_tau_central_square_Nm"])))
    blocks += [
        Table(("region", "M1 [N·m]", "M2 [N·m]", "M3 [N·m]"), rows,
              caption="Largest |τ_st| of M1–M3, and the region each is taken over. The maps' maxima sit next "
                      "to the singularity curve; the regular test region stays away from it."),
    ]
    return blocks


def _dynamics_blocks(n: dict, sections: dict) -> list[Block]:
    dy, rp = n["dynamics"], n["replay"]
    extra = [label for *_, s in sections.values() if isinstance(s, EngineSection)
             for label in (*s.efforts, *s.errors)]
    per = dy["rel_diff_paper_printed_per_actuator"]
    caption = (
        "Top: efforts of M1–M3 (N·m) and M4 (N) along the trajectory: Pinocchio, the paper's model corrected "
        "(on top of it) and as printed. Bottom: |q_a − q_a,ref| of the open-loop forward replay, rad (θ1–θ3) "
        "and m (Z), log scale." + (f" Optional engines' curves: {'; '.join(extra)}." if extra else "")
        + f" Both rows share the time axis 0–{rp['duration_s']:g} s; the dotted line is the arrival "
        f"({dy['duration_s']:.3g} s), after which the reference holds the final pose at rest and the replay "
        "applies its static efforts. The replay error jumps at arrival: there the quintic's jerk drops to "
        "zero, so the efforts' rate has a kink, and the RK4 step across it loses its order and leaves a "
        "small velocity error (it shrinks 5–6× when dt is halved: an integration error, not a model "
        "error; the same kink at t = 0 falls on a step boundary), which the open-loop replay then carries: "
        "the error grows linearly, and the machine is unstable about its motion in open loop (errors grow "
        "like e^{6t}). With sampled efforts use the tracking mode (`reference=traj`)."
    )
    return [
        Heading("Dynamics along the paper-like trajectory (paper Figs. 6–7)"),
        Paragraph(
            f"The trajectory: rest to rest from {_pose(dy['start_pose'])} to {_pose(dy['end_pose'])}, x, y, "
            "θ and z moving together with the quintic law s(τ) = 10τ³ − 15τ⁴ + 6τ⁵, timed so that the peak "
            f"linear acceleration is {fmt(dy['peak_linear_acceleration_mps2'], 6)} m/s²: it lasts "
            f"{dy['duration_s']:.4g} s ({dy['samples']} samples at 1 kHz)."
        ),
        Table(("", *(f"{a} [{u}]" for a, u in zip(ACTUATORS, UNITS))),
              [("peak |effort|", *(fmt(x, 5) for x in dy["peak_abs_effort"])),
               ("paper's model as printed vs Pinocchio", *(pct(x) for x in per))],
              caption="Peak efforts (Pinocchio, closed-loop RNEA), and the largest difference of the paper's "
                      "model as printed from them, relative to each actuator's peak."),
        Paragraph(
            f"The paper's model corrected (docs/typos.md) agrees with Pinocchio to "
            f"{pct(dy['rel_diff_paper_corrected'])} of each actuator's peak; as printed it differs by up to "
            f"{pct(dy['rel_diff_paper_printed'])} (mostly M_p2's repeated line in Appendix 2)."
        ),
        Paragraph(
            "The forward replay (the role of ADAMS): Pinocchio's constrained forward dynamics, RK4 with dt "
            f"= {rp['dt_s'] * 1e3:g} ms over {rp['duration_s']:g} s, open loop, driven by the exact efforts "
            f"at every stage. Largest |q_a error| {rp['max_abs_q_a_error_until_arrival']:.1e} (rad, m) until "
            f"arrival, {rp['max_abs_q_a_error']:.1e} at {rp['duration_s']:g} s; closure residual ≤ "
            f"{rp['max_closure_residual_m']:.1e} m; energy balance error ≤ "
            f"{rp['max_abs_energy_error_J']:.1e} J."
        ),
        Figure("fig6_7_dynamics.png", caption, alt="dynamics"),
        Page("animation.html", "The motion in the meshcat viewer, the bars coloured by the efforts "
             "(self-contained page, opens without a server).", height_px=520),
    ]  # fmt: skip


_METHOD_NAMES = {"time_optimal": "time-optimal (TOPP-RA)", "scaled": "scaled smooth law"}


def _cycle_blocks(c: dict) -> list[Block]:
    lim = c["limits"]
    rows: list[tuple[str, ...]] = []
    for label, by_method in c["results"].items():
        for method, r in by_method.items():
            if "error" in r:
                rows.append((MAP_TITLES[label], _METHOD_NAMES[method], "infeasible: " + r["error"], "", "", ""))
                continue
            b = r["binding"]
            rows.append((MAP_TITLES[label], _METHOD_NAMES[method], f"{r['duration']:.4f}",
                         f"{r['picks_per_minute']:.1f}", f"{r['move_duration']:.4f}",
                         f"{b['quantity']} of {b['actuator']}"))
    blocks: list[Block] = [
        Paragraph(
            "**Adept cycle**: 25 mm up, 305 mm across, 25 mm down and back, corners rounded, at z = −0.45 m "
            f"(`pp.trajectory.adept_cycle`), timed under the actuator limits of {c['limits_source']}: |τ| ≤ "
            + ", ".join(f"{x:g}" for x in lim["effort"][:3]) + f" N·m (M1–M3) and {lim['effort'][3]:g} N (M4), "
            "|q̇_a| ≤ " + ", ".join(f"{x:g}" for x in lim["speed"][:3]) + f" rad/s and {lim['speed'][3]:g} m/s; "
            "no payload, no dwell. **Time-optimal**: TOPP-RA through the "
            "closed-loop inverse dynamics, bang-bang in the efforts (`pp.cycle.time_optimal`); **scaled**: "
            "the path's smooth timing law stretched until one limit is reached, the profile a machine would "
            "run (`pp.cycle.scaled`). Cycle time = both moves (docs/cycle-time.md)."
        ),
        Table(("machine", "timing", "cycle [s]", "picks per minute [1/min]", "one move [s]", "binding limit"),
              rows, caption="The Adept cycle under the actuator limits, for the parameter set and its balanced "
                            "version."),
    ]  # fmt: skip
    if "cycle_efforts" in c.get("files", {}):
        blocks.append(Figure("cycle_efforts.png", "Efforts (N·m for M1–M3, N for M4) and speeds (rad/s, m/s) "
                             "of the four actuators along the time-optimal Adept cycle of the machine as given, "
                             "against their limits (dashed); the dotted lines are the arrivals at the place and "
                             "the pick points.", alt="cycle efforts"))
    return blocks


def _machine_at_work_blocks(n: dict) -> list[Block]:
    w, dx = n["machine_at_work"]["shaking"], n["machine_at_work"]["dexterity"]
    rows: list[tuple[str, ...]] = [
        (MAP_TITLES[label], fmt(s["moving_mass_kg"], 5), f"{s['peak_horizontal_force_N']:.3g}",
         f"{s['peak_horizontal_component_N']:.3g}", f"{s['peak_vertical_force_N']:.3g}",
         f"{s['peak_moment_Nm']:.3g}", f"{s['peak_vertical_moment_Nm']:.3g}") for label, s in w.items()]
    blocks: list[Block] = [
        Heading("The machine at work"),
        *(_cycle_blocks(n["machine_at_work"]["cycle"]) if "cycle" in n["machine_at_work"] else []),
        Paragraph(
            "**Base wrench**: the force F (N) and the moment M_O (N·m, about the base origin O) that the "
            "moving machine exerts on its base, world axes: F = M g − dP/dt, M_O = c × M g − dH_O/dt, with M "
            "the moving mass, c its centre of mass, P its linear momentum and H_O its angular momentum about "
            "O (the closure forces and the motors' torques are internal and cancel). At rest it is the "
            "weight. **Shaking wrench**: its dynamic part, (−dP/dt, −dH_O/dt) — what dynamic balancing sets "
            "out to cancel. Computed along the paper-like trajectory (every 1-kHz sample) from Pinocchio's "
            "centroidal momentum; checked against MuJoCo's reactions and finite differences of the momentum "
            "(tests)."
        ),
        Table(("machine", "moving mass [kg]", "peak |(F_x, F_y)| [N]", "peak max(|F_x|, |F_y|) [N]",
               "peak |F_z| [N]", "peak |M_O| [N·m]", "peak |M_z| [N·m]"), rows,
              caption="Peaks of the shaking wrench along the paper-like trajectory. The horizontal force is "
                      "given as a magnitude and as its largest single component."),
    ]  # fmt: skip
    labels = list(w)
    if len(labels) == 2:
        a, b = w[labels[0]], w[labels[1]]
        blocks.append(Paragraph(
            f"{MAP_TITLES[labels[1]].capitalize()} vs {MAP_TITLES[labels[0]]}: the peak horizontal shaking "
            f"force goes from {a['peak_horizontal_force_N']:.3g} to {b['peak_horizontal_force_N']:.3g} N "
            f"({b['peak_horizontal_force_N'] / a['peak_horizontal_force_N']:.2f}×), the vertical from "
            f"{a['peak_vertical_force_N']:.3g} to {b['peak_vertical_force_N']:.3g} N "
            f"({b['peak_vertical_force_N'] / a['peak_vertical_force_N']:.2f}×), the moment from "
            f"{a['peak_moment_Nm']:.3g} to {b['peak_moment_Nm']:.3g} N·m "
            f"({b['peak_moment_Nm'] / a['peak_moment_Nm']:.2f}×): static balancing moves the legs' centre of "
            "mass, and with it the momentum."
        ))
    blocks.append(Figure("shaking.png", "The shaking wrench along the paper-like trajectory: the horizontal "
                         "force |(F_x, F_y)| and the vertical force F_z (N), the moment |M_O| about the base "
                         "origin (N·m); the dotted line is the arrival.", alt="shaking wrench"))
    maps = dx["maps"]
    iso = dx["isotropic_pose"]
    blocks += [
        Paragraph(
            "**Dexterity** κ⁻¹ = σ_min/σ_max of the dimensionless actuation Jacobian J_L = diag(1, 1, 1, 1/L) "
            "· ∂(θ1, θ2, θ3, Z)/∂(x, y, θ, z) · diag(L, L, 1, L): 1 where the machine is isotropic, 0 at a "
            f"singularity. **Characteristic length** L = R_pl = {dx['length_m']:g} m, the platform radius: "
            "a turn θ̇ moves the legs' attachment points at R_pl θ̇, so every column of J_L moves them alike. "
            f"Angeles' characteristic length (the L for which the machine is isotropic somewhere) is "
            f"{dx['isotropic_length_m']:.4g} m, reached at x = y = 0, θ = ±{_degrees(iso[2])} (any z)."
        ),
        Paragraph(
            f"**Global conditioning index** GCI = mean κ⁻¹ over the regular test region ({REGION_TEXT}, "
            f"nominal working mode): **{dx['gci']:.4f}** ± {dx['gci_standard_error']:.1g} (standard error; "
            f"{dx['gci_samples']} uniform draws, seed {dx['gci_seed']}). The masses do not enter it: a "
            "counterweighted machine has the same dexterity."
        ),
        Figure("dexterity_map.png",
               "Dexterity κ⁻¹ over the workspace inside the black boundary (the torque maps' grid, "
               f"{dx['map_resolution']} × {dx['map_resolution']} points), "
               + "; ".join(f"θ = {_degrees(m['theta_rad'])}, z = {m['z_m']:g} m: min {m['min']:.3g}, max "
                           f"{m['max']:.3g}" for m in maps) + ". It collapses at the type-II singularity curve.",
               alt="dexterity maps"),
    ]  # fmt: skip
    return blocks


def build_document(n: dict, params: PaminsaParameters, sections: dict) -> Document:
    m = n["model"]
    doc = Document("PAMINSA report")
    doc.add(
        Paragraph("Machine: the PAMINSA parallel manipulator (DETC2005-84679). Parameter set: "
                  f"**{n['params_source']}**"
                  + (" — **balanced as given**." if n["as_given"]["balanced"] else ".")
                  + " Computed with paminsa-pin (Pinocchio 4.1); SI units (m, rad, kg, N, N·m, s); angles "
                    "also in °."),
        *_definitions(n),
        Heading("Parameters"),
        Table(("name", "value", "unit", "meaning"), _parameter_rows(params),
              caption=f"Every parameter of the machine — {n['params_source']}; inertias about the centre "
                      "of mass."),
    )  # fmt: skip
    cws: list[tuple[str, ...]] = [(str(i + 1), c.location, f"{c.mass:.6g}", f"{c.d:g}")
                                  for i, c in enumerate(params.counterweights) if c is not None]  # fmt: skip
    doc.add(Table(("leg", "location", "mass [kg]", "d [m]"), cws, caption="Counterweights of the parameter "
                  "set.") if cws else Paragraph("Counterweights: none."))
    doc.add(
        Heading("Model"),
        Table(("bodies", "joints", "nq", "nv", "closures", "closure rows", "independent rows", "mobility",
               "total mass [kg]"),
              [(*(str(m[k]) for k in ("bodies", "joints", "nq", "nv", "closures", "closure_rows",
                                      "independent_rows", "mobility")), fmt(m["total_mass_kg"]))],
              caption="The Pinocchio model of the machine."),
        Paragraph("Columns: **bodies**, **joints** of the kinematic tree (URDF); **nq**, **nv** its "
                  "configuration and velocity dimensions; **closures** the point-anchor constraints that "
                  "close the loops, 3 **closure rows** each, of which **independent rows** are linearly "
                  "independent; **mobility** = nv − independent rows, the machine's degrees of freedom; "
                  "**total mass** of the model's bodies."),
        *_statics_blocks(n), *_balancing_blocks(n, params), *_maps_blocks(n), *_dynamics_blocks(n, sections),
        *_machine_at_work_blocks(n),
    )  # fmt: skip
    for title, module, s in sections.values():
        if isinstance(s, EngineSection):
            doc.add(Heading(title), Paragraph(f"Included because the `{module}` module is "
                                              "installed."), *s.blocks)
        else:
            doc.add(Heading(title), Paragraph(f"Skipped: {s}."))
    return doc
