"""Parameters of the time-domain simulator: the contact force law, the surface, the numerics.

Frozen dataclasses in SI units; every field carries ``metadata={"unit", "symbol", "doc",
"range"}`` like :mod:`tapgrowth.params` (the doc of each field gives the reason of its
bounds), and an invalid value raises :class:`~tapgrowth.errors.ParameterError` naming the
parameter, its value and the allowed range.  The cantilever and the tip are
:class:`tapgrowth.params.Cantilever` and :class:`tapgrowth.params.Tip`.

Geometry and signs (used everywhere in :mod:`tapgrowth.dynamics`)
-----------------------------------------------------------------
* ``z`` is the tip displacement from its rest position, positive **upward** (away from the
  sample); ``zc`` (``D``) is the distance from the rest position of the tip to the undeformed
  sample surface; ``h`` is the height of the sample surface under the tip, positive upward.
* The gap is ``d = zc + z − h``.  Contact: ``d ≤ a0`` (the contact distance), indentation
  ``δ = a0 − d``.
* ``F_ts`` is the force **on the tip**, positive upward (repulsive); the force on the sample
  is ``F_s = −F_ts``, positive upward (the attraction pulls the sample up, Eq. 10 with a
  positive F).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from tapgrowth.errors import ParameterError
from tapgrowth.params import Tip
from tapgrowth.params import param_field as _f
from tapgrowth.params import validate_fields as _validate

if TYPE_CHECKING:
    from tapgrowth.materials import RelaxationSpectrum

__all__ = [
    "FIELD_READERS",
    "FORCE_LAWS",
    "KERNELS",
    "LAW_DMT",
    "LAW_JKR",
    "LAW_RECT",
    "MAXWELL",
    "MAX_ARMS",
    "MAX_MODES",
    "PROTOCOLS",
    "SAMPLE_FORCES",
    "SCHEMES",
    "SURFACES",
    "SURFACE_KINDS",
    "SURFACE_UNREAD",
    "ContactModel",
    "KernelFamily",
    "Numerics",
    "Surface",
    "check_fields",
    "check_given",
    "check_supported",
]

LAW_DMT, LAW_RECT, LAW_JKR = 0, 1, 2
"""Codes of the compiled force laws (:func:`tapgrowth.dynamics.forces.tip_force`)."""

FORCE_LAWS: dict[str, int] = {
    "vdw-dmt": LAW_DMT,
    "vdw-dmt-viscous": LAW_DMT,  # the same law; the damping is its own coefficient
    "rectangular": LAW_RECT,
    "jkr": LAW_JKR,
}
"""Force laws by name and the code of the compiled law the kernels are specialised for."""

SURFACE_KINDS: dict[str, int] = {"rigid": 0, "kelvin-voigt": 1, "sls": 2}
"""Surface models of the specialised point-mass kernels by name and kernel code."""

MAXWELL = "generalized-maxwell"
"""The generalized-Maxwell surface, integrated by its own kernel
(:mod:`tapgrowth.dynamics.maxwell`)."""

SURFACES: tuple[str, ...] = (*SURFACE_KINDS, MAXWELL)
"""Every surface model by name (the choices of ``Surface.kind``)."""

MAX_ARMS = 1000
"""The most Maxwell arms of a surface (published Prony series have tens)."""

SAMPLE_FORCES: dict[str, int] = {"total": 0, "attractive": 1}
"""What force the surface feels: the whole −F_ts (Newton's third law) or only its attractive
part (the paper's assumption that only the attraction acts on the polymer)."""

SCHEMES: tuple[str, ...] = ("ifrk4", "rk4")
"""Time-stepping schemes by name (the choices of ``Numerics.scheme``): integrating-factor
(Lawson) RK4 and classical RK4 (:mod:`tapgrowth.dynamics.integrator`)."""

MAX_MODES = 3
"""The largest number of flexural eigenmodes of the cantilever."""

PROTOCOLS: tuple[str, ...] = ("stepwise", "from-rest", "ramp")
"""The spectroscopy protocols (:mod:`tapgrowth.dynamics.spectroscopy`): the stepwise curve with
the state carried from point to point, the stepwise curve with every point from rest
(``from_rest``), the continuous piezo ramp."""


@dataclass(frozen=True)
class KernelFamily:
    """What one family of compiled kernels integrates: a declaration, read by
    :func:`check_supported` before anything runs (every other combination is refused, naming
    the options and what is supported) and walked by tests/dynamics/test_dyn_support.py.

    ``modes`` are the numbers of flexural eigenmodes of the lever it takes; ``note`` says, for
    the messages, what is special about it."""

    name: str
    surfaces: tuple[str, ...]
    laws: tuple[str, ...]
    modes: tuple[int, ...]
    schemes: tuple[str, ...]
    protocols: tuple[str, ...]
    note: str = ""

    def covers(self, law: str, surface: str, n_modes: int, scheme: str, protocol: str) -> bool:
        """Whether this family runs that combination."""
        return (
            law in self.laws
            and surface in self.surfaces
            and n_modes in self.modes
            and scheme in self.schemes
            and protocol in self.protocols
        )


KERNELS: tuple[KernelFamily, ...] = (
    KernelFamily(
        "point-mass",
        tuple(SURFACE_KINDS),
        tuple(FORCE_LAWS),
        (1,),
        SCHEMES,
        PROTOCOLS,
        "tapgrowth.dynamics.integrator, one kernel per scheme × surface × law",
    ),
    KernelFamily(
        "multi-mode",
        tuple(SURFACE_KINDS),
        tuple(FORCE_LAWS),
        tuple(range(2, MAX_MODES + 1)),
        ("ifrk4",),
        PROTOCOLS,
        "a lever of several eigenmodes is integrated by the Lawson scheme only",
    ),
    KernelFamily(
        "generalized-maxwell",
        (MAXWELL,),
        ("vdw-dmt",),
        tuple(range(1, MAX_MODES + 1)),
        ("ifrk4",),
        PROTOCOLS,
        "the generalized-Maxwell surface carries its own contact law, the DMT one (van der Waals "
        "out of contact, the adhesion held at its contact value plus the Lee-Radok Hertz "
        "repulsion of the Prony series, E* = 4G) and its own integrating-factor impulse scheme, "
        "which 'ifrk4' selects (tapgrowth.dynamics.maxwell)",
    ),
)
"""Every kernel family and what it runs: the one declaration of the supported combinations of
surface × force law × number of eigenmodes × scheme × protocol."""


def _listed(values: tuple[Any, ...]) -> str:
    return ", ".join(repr(v) for v in values)


def check_supported(
    force_law: str, kind: str, n_modes: int, scheme: str, protocol: str = "stepwise"
) -> None:
    """Refuse (:class:`~tapgrowth.errors.ParameterError`) a combination of force law, surface,
    number of eigenmodes, scheme and protocol that no kernel family of :data:`KERNELS`
    implements, naming the options at odds and what is supported."""
    if any(k.covers(force_law, kind, n_modes, scheme, protocol) for k in KERNELS):
        return
    on_surface = [k for k in KERNELS if kind in k.surfaces]
    with_law = [k for k in on_surface if force_law in k.laws]
    if not with_law:
        laws = tuple(dict.fromkeys(law for k in on_surface for law in k.laws))
        where = tuple(dict.fromkeys(s for k in KERNELS if force_law in k.laws for s in k.surfaces))
        note = "; ".join(k.note for k in on_surface if k.note and set(k.laws) != set(FORCE_LAWS))
        raise ParameterError(
            f"force_law = {force_law!r} with kind = {kind!r}: not implemented; over that surface "
            f"allowed force_law {_listed(laws)}, and {force_law!r} runs over kind {_listed(where)}"
            + (f" ({note})" if note else "")
        )
    with_modes = [k for k in with_law if n_modes in k.modes]
    if not with_modes:
        modes = tuple(sorted({m for k in with_law for m in k.modes}))
        raise ParameterError(
            f"modes = {n_modes} with kind = {kind!r} and force_law = {force_law!r}: not "
            f"implemented; allowed {modes[0]} to {modes[-1]} eigenmodes"
        )
    with_scheme = [k for k in with_modes if scheme in k.schemes]
    if not with_scheme:
        schemes = tuple(dict.fromkeys(s for k in with_modes for s in k.schemes))
        note = "; ".join(k.note for k in with_modes if k.note)
        raise ParameterError(
            f"scheme = {scheme!r} with kind = {kind!r}, force_law = {force_law!r} and "
            f"{n_modes} eigenmode(s): not implemented; allowed scheme {_listed(schemes)} ({note})"
        )
    protocols = tuple(dict.fromkeys(p for k in with_scheme for p in k.protocols))
    raise ParameterError(
        f"protocol = {protocol!r} with kind = {kind!r}, force_law = {force_law!r}, scheme = "
        f"{scheme!r} and {n_modes} eigenmode(s): not implemented; allowed {_listed(protocols)}"
    )


# The fields of the contact model and the surface that not every law or surface reads: for each,
# the force laws and surfaces that read it.  A value other than the field's default where the
# law and the surface both ignore it is refused (:func:`check_fields`).  The rigid surface
# is listed for ``compliance``, ``relaxation_time`` and ``sample_force``, which it does not
# read either: TappingSystem.from_flat fills the compliance of every point-mass surface from
# j0_fext and the app passes them with every surface, so refusing them there is left to the
# redesign of the simulator (issue 19).
FIELD_READERS: dict[str, tuple[str, ...]] = {
    "effective_modulus": tuple(SURFACE_KINDS),
    "work_of_adhesion": ("jkr",),
    "step_force": ("rectangular",),
    "compliance": tuple(SURFACE_KINDS),
    "relaxation_time": tuple(SURFACE_KINDS),
    "sample_force": tuple(SURFACE_KINDS),
    "glassy_compliance": ("sls",),
    "equilibrium_modulus": (MAXWELL,),
    "min_arm_time": (MAXWELL,),
    "prony_times": (MAXWELL,),
    "prony_moduli": (MAXWELL,),
}
"""For each field of :class:`ContactModel` and :class:`Surface` that not every law or surface
reads, the force laws and surfaces that read it (:func:`check_fields`)."""

SURFACE_UNREAD: dict[str, tuple[str, ...]] = {
    "rigid": ("compliance", "j0_fext", "relaxation_time", "sample_force"),
}
"""For a surface, the flat inputs of :meth:`~tapgrowth.dynamics.TappingSystem.from_flat`
that it does not read although :data:`FIELD_READERS` lists the point-mass surfaces together:
the rigid surface has no compliance, no creep and no force acting on it.  ``from_flat`` still
fills the rigid surface's compliance from the default J0·F_ext (the app passes every field of
its page with every surface), so the refusal is of inputs *given by name* at the edges
(:func:`check_given`: the CLI and the sweeps)."""


def check_given(kind: str, given: Iterable[str]) -> None:
    """Refuse (:class:`~tapgrowth.errors.ParameterError`) inputs given by name that the
    surface ``kind`` does not read (:data:`SURFACE_UNREAD`), naming them and the surfaces
    that read them."""
    unread = [name for name in SURFACE_UNREAD.get(kind, ()) if name in given]
    if unread:
        readers = [k for k in SURFACE_KINDS if k not in SURFACE_UNREAD]
        raise ParameterError(
            f"{', '.join(unread)}: not read by kind = {kind!r} (a rigid surface neither creeps "
            f"nor deforms; read by {_listed(tuple(readers))}); leave "
            f"{'them' if len(unread) > 1 else 'it'} out or choose such a surface"
        )


# the CLI flag where it is not the field's name (the messages name both)
_FIELD_FLAGS = {"prony_times": "--prony", "prony_moduli": "--prony"}


def check_fields(contact: ContactModel, surface: Surface) -> None:
    """Refuse (:class:`~tapgrowth.errors.ParameterError`) a field of ``contact`` or
    ``surface`` set away from its default where neither the force law nor the surface reads it
    (:data:`FIELD_READERS`), naming the field, the law or surface and what reads it."""
    import dataclasses

    for part in (contact, surface):
        for f in dataclasses.fields(part):
            readers = FIELD_READERS.get(f.name)
            if readers is None or contact.force_law in readers or surface.kind in readers:
                continue
            value = getattr(part, f.name)
            default = f.default if f.default_factory is dataclasses.MISSING else f.default_factory()
            if value == default:
                continue
            flag = _FIELD_FLAGS.get(f.name)
            name = f"{f.name} (given by {flag})" if flag else f.name
            shown = f"{len(value)} values" if isinstance(value, tuple) else repr(value)
            fix = f"leave out {flag}" if flag else f"leave it at its default {default!r}"
            raise ParameterError(
                f"{name} = {shown}: not read by force_law = {contact.force_law!r} over kind = "
                f"{surface.kind!r} (read by {_listed(readers)} only); {fix} or choose a model "
                "that reads it"
            )


@dataclass(frozen=True)
class ContactModel:
    """The tip-sample force law.

    ``"vdw-dmt"``: F_ts = −HR/(6d²) for d > a0 (Eq. 4); for d ≤ a0 the DMT contact
    F_ts = −HR/(6a0²) + (4/3) E* √R δ^{3/2}, δ = a0 − d (Hertz repulsion plus the adhesion held
    at its contact value, :func:`tapgrowth.physics.forces.dmt_contact_force`).
    ``"vdw-dmt-viscous"``: the same plus the viscous contact damping η √(Rδ) dδ/dt, which always
    opposes the indentation rate (−η√(Rδ)·dδ/dt written for the force on the
    sample).  ``"rectangular"``: the paper's step force (Sec. III.B, Fig. 6): a constant
    attraction ``step_force`` (F_ext, default HR/(6a0²)) while d ≤ d_c, zero beyond, and the
    same Hertz repulsion (and optional damping) for d ≤ a0 so that the tip cannot enter the
    sample.  ``"jkr"``: van der Waals out of contact, the Johnson-Kendall-Roberts contact of
    work of adhesion ``work_of_adhesion`` (pull-off force (3/2)πRW) formed at d = a0 on
    approach and broken at the end of the JKR branch on retraction
    (:mod:`tapgrowth.dynamics.forces`).
    """

    force_law: str = _f("vdw-dmt", "", "", "force law", choices=tuple(FORCE_LAWS))
    effective_modulus: float = _f(
        1.0e9,
        "Pa",
        "E*",
        "effective (reduced) contact modulus; positive and at most 10 TPa (diamond on "
        "diamond is 0.6 TPa)",
        0.0,
        1e13,
    )
    contact_damping: float = _f(
        0.0,
        "Pa*s",
        "η",
        "viscous contact damping coefficient; from 0 (none) to 1e6 Pa·s (above the "
        "viscosity of polymer melts)",
        0.0,
        1e6,
        low_inclusive=True,
    )
    step_force: float | None = _f(
        None,
        "N",
        "F_ext",
        "attraction of the rectangular law (None: HR/(6a0²)); positive and at most 1 mN "
        "(AFM forces are nN to µN)",
        0.0,
        1e-3,
    )
    work_of_adhesion: float = _f(
        0.05,
        "J/m^2",
        "W",
        "work of adhesion of the JKR law (pull-off force 1.5πRW); from 0 (Hertz) to 5 J/m² "
        "(above the 1-2 J/m² of clean metal contacts; van der Waals solids are 0.01-0.1)",
        0.0,
        5.0,
        low_inclusive=True,
    )

    def __post_init__(self) -> None:
        _validate(self)
        if self.contact_damping > 0 and self.force_law == "vdw-dmt":
            object.__setattr__(self, "force_law", "vdw-dmt-viscous")

    def step_force_for(self, tip: Tip) -> float:
        """F_ext [N] of the rectangular law: the given one or Eq. 4 at a0 (3.06 nN by default)."""
        return tip.force_at_contact if self.step_force is None else self.step_force


@dataclass(frozen=True)
class Surface:
    """The sample surface under the tip (Sec. III.C, Eqs. 8-10 made local in time).

    ``"rigid"``: h = 0.  ``"kelvin-voigt"``: τ_N dh/dt + h = J0 F_s(t), the differential form
    of Eq. 10 with the creep function of Eq. 9 and the instantaneous force.  ``"sls"``: the
    standard linear solid of creep function J(t) = J_g + (J0 − J_g)(1 − exp(−t/τ_N))
    (:func:`tapgrowth.physics.rheology.sls_creep_compliance`): h = h_g + h_v with
    h_g = J_g F_s (instantaneous) and τ_N dh_v/dt + h_v = (J0 − J_g) F_s.
    ``"generalized-maxwell"``: the arms ``prony_times``/``prony_moduli`` (τ_i, G_i) and
    ``equilibrium_modulus`` G_e of a Prony series G(t) = G_e + Σ G_i e^{−t/τ_i} in the
    Lee-Radok Hertz contact of López-Guerra & Solares (:mod:`tapgrowth.dynamics.maxwell`);
    that surface carries its own contact law (the contact model is not used) and ignores
    ``compliance``, ``relaxation_time``, ``glassy_compliance`` and ``sample_force``.
    """

    kind: str = _f("rigid", "", "", "surface model", choices=SURFACES)
    compliance: float = _f(
        1.0,
        "m/N",
        "J_0",
        "equilibrium (relaxed) compliance; from 0 (rigid) to 1e6 m/N (a stiffness of "
        "1 µN/m, far softer than any polymer under a tip)",
        0.0,
        1e6,
        low_inclusive=True,
    )
    relaxation_time: float = _f(
        143e-6,
        "s",
        "τ_N",
        "surface relaxation time; positive and at most 1e6 s (some ten days)",
        0.0,
        1e6,
    )
    glassy_compliance: float = _f(
        0.0,
        "m/N",
        "J_g",
        "instantaneous compliance (SLS only); from 0 to 1e6 m/N like the compliance, and at "
        "most the compliance",
        0.0,
        1e6,
        low_inclusive=True,
    )
    sample_force: str = _f(
        "total", "", "", "force felt by the surface", choices=tuple(SAMPLE_FORCES)
    )
    equilibrium_modulus: float = _f(
        0.0,
        "Pa",
        "G_e",
        "equilibrium shear modulus of the generalized-Maxwell surface; from 0 (a liquid-like "
        "series, the PIB setup) to 1e12 Pa (above diamond)",
        0.0,
        1e12,
        low_inclusive=True,
    )
    min_arm_time: float = _f(
        0.0,
        "s",
        "τ_min",
        "Maxwell arms with τ_i at most this are dropped (0: all kept; the published PIB "
        "tables drop τ_i ≤ 3.6 ns); from 0 to 1e6 s",
        0.0,
        1e6,
        low_inclusive=True,
    )
    prony_times: tuple[float, ...] = field(default=())
    """τ_i [s] of the Maxwell arms (generalized-Maxwell surface; not a CLI option: ``--prony``
    reads them from a file)."""
    prony_moduli: tuple[float, ...] = field(default=())
    """G_i [Pa] of the Maxwell arms (shear moduli, ν = 1/2), the same length as
    ``prony_times``."""

    def __post_init__(self) -> None:
        _validate(self)
        times = tuple(float(t) for t in self.prony_times)
        moduli = tuple(float(g) for g in self.prony_moduli)
        object.__setattr__(self, "prony_times", times)
        object.__setattr__(self, "prony_moduli", moduli)
        if len(times) != len(moduli):
            raise ParameterError(
                f"prony_times ({len(times)} values) and prony_moduli ({len(moduli)} values): "
                "must have the same length"
            )
        if len(times) > MAX_ARMS:
            raise ParameterError(f"prony_times: {len(times)} arms, allowed at most {MAX_ARMS}")
        for t in times:
            if not (math.isfinite(t) and 0.0 < t <= 1e12):
                raise ParameterError(
                    f"prony_times: τ_i = {t!r} s is out of range: (0, 1e12] s (above 30000 years)"
                )
        for g in moduli:
            if not (math.isfinite(g) and 0.0 <= g <= 1e12):
                raise ParameterError(f"prony_moduli: G_i = {g!r} Pa is out of range: [0, 1e12] Pa")
        if self.kind == MAXWELL:
            kept = [g for t, g in zip(times, moduli, strict=True) if t > self.min_arm_time]
            if self.equilibrium_modulus + sum(kept) <= 0.0:
                raise ParameterError(
                    "prony_moduli: the generalized-Maxwell surface needs G_e + Σ G_i > 0 over "
                    f"the arms kept (τ_i > min_arm_time = {self.min_arm_time!r} s)"
                )
        if self.kind == "sls" and self.glassy_compliance > self.compliance:
            raise ParameterError(
                f"glassy_compliance = {self.glassy_compliance!r} m/N is out of range: "
                f"allowed [0, compliance = {self.compliance!r}] m/N"
            )

    @classmethod
    def from_spectrum(cls, spectrum: RelaxationSpectrum, **kwargs: Any) -> Surface:
        """The generalized-Maxwell surface of a :class:`tapgrowth.materials.RelaxationSpectrum`
        (its τ_i, G_i and G_e; e.g. ``RelaxationSpectrum.from_file("PIB.txt")``); ``kwargs``
        the other fields (``min_arm_time``...)."""
        return cls(
            kind=MAXWELL,
            prony_times=tuple(spectrum.times),
            prony_moduli=tuple(spectrum.moduli),
            equilibrium_modulus=spectrum.equilibrium_modulus,
            **kwargs,
        )

    def kept_arms(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """(τ_i, G_i) of the arms with τ_i > ``min_arm_time``."""
        pairs = [
            (t, g)
            for t, g in zip(self.prony_times, self.prony_moduli, strict=True)
            if t > self.min_arm_time
        ]
        return tuple(t for t, _ in pairs), tuple(g for _, g in pairs)

    @classmethod
    def from_product(
        cls,
        j0_fext: float,
        relaxation_time: float,
        tip: Tip,
        kind: str = "kelvin-voigt",
        **kwargs: Any,
    ) -> Surface:
        """Map the paper's J0·F_ext [m] and τ_N to a surface: J0 = J0·F_ext / F_ext(a0), with
        F_ext(a0) = HR/(6 a0²) (Eq. 4 at the contact distance; 3.06 nN for the defaults, so the
        Fig. 7 value 15 nm gives J0 = 4.9 m/N, a stiffness of 0.20 N/m)."""
        return cls(
            kind=kind,
            compliance=tip.compliance_from_product(j0_fext),
            relaxation_time=relaxation_time,
            **kwargs,
        )


@dataclass(frozen=True)
class Numerics:
    """Fixed-step integration and lock-in settings.

    ``steps_per_period`` steps per drive period; each point of a stepwise curve runs
    ``periods_per_point`` periods and demodulates the last ``averaging_periods`` of them
    (default: the last fifth).  ``scheme``: ``"ifrk4"`` (integrating-factor Lawson RK4: the
    driven damped oscillator and the surface relaxation propagated exactly, RK4 on the
    tip-sample force only, steps split where the gap crosses a switch of the force law) or
    ``"rk4"`` (classical RK4, kept for comparison).
    """

    steps_per_period: int = _f(
        512,
        "",
        "N",
        "integration steps per drive period; at least 8 (fewer cannot resolve a period) and "
        "at most 1e6 (beyond, round-off dominates)",
        8,
        1_000_000,
        low_inclusive=True,
        integer=True,
    )
    periods_per_point: int = _f(
        600,
        "",
        "",
        "drive periods per distance point; at least 1 and at most 1e8 (some 5 min of a "
        "300 kHz lever per point)",
        1,
        100_000_000,
        low_inclusive=True,
        integer=True,
    )
    averaging_periods: int | None = _f(
        None,
        "",
        "",
        "periods demodulated at the end of each point; None: the last fifth; at least 1, "
        "at most 1e8 and at most periods_per_point",
        1,
        100_000_000,
        low_inclusive=True,
        integer=True,
    )

    scheme: str = _f("ifrk4", "", "", "time-stepping scheme", choices=SCHEMES)

    def __post_init__(self) -> None:
        _validate(self)
        if self.averaging_periods is not None and self.averaging_periods > self.periods_per_point:
            raise ParameterError(
                f"averaging_periods = {self.averaging_periods!r} is out of range: allowed "
                f"[1, periods_per_point = {self.periods_per_point}]"
            )

    @property
    def window(self) -> int:
        """The number of demodulated periods at the end of each point."""
        if self.averaging_periods is not None:
            return int(self.averaging_periods)
        return max(1, int(self.periods_per_point) // 5)
