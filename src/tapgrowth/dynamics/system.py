"""The simulated system: cantilever + tip + contact law + surface + free amplitude, and its
scaling to the kernel's dimensionless variables (lengths in A_f, time u = ωt, forces in k A_f).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from tapgrowth.dynamics.forces import force_coefficients, force_law_code
from tapgrowth.dynamics.params import (
    FIELD_READERS,
    MAX_MODES,
    MAXWELL,
    SAMPLE_FORCES,
    SURFACE_KINDS,
    ContactModel,
    Numerics,
    Surface,
    check_fields,
    check_supported,
)
from tapgrowth.errors import ParameterError
from tapgrowth.params import Cantilever, Polymer, Tip, describe, flat_fields, split_flat
from tapgrowth.params import param_field as _f
from tapgrowth.params import validate_fields as _validate
from tapgrowth.physics.oscillator import free_phase

__all__ = ["DistanceRange", "TappingSystem"]

# The default distance range of an approach-retract curve, relative to the free amplitude:
# from A_f + 12 nm (the tip far from the sample) down to A_f - 4 nm, in steps of 0.5 nm.
ZC_ABOVE_AMPLITUDE = 12e-9
ZC_BELOW_AMPLITUDE = 4e-9


@dataclass(frozen=True)
class TappingSystem:
    """Everything the time-domain simulator needs (SI).

    ``free_amplitude`` A_f [m] is the free amplitude **at the drive frequency**; the drive force
    is F_d = k A_f sqrt((1 − r²)² + (r/Q)²), r = ω/ω0 (Eq. 1 with a = F_d/k, β = ω0/2Q).
    """

    cantilever: Cantilever = field(default_factory=Cantilever)
    tip: Tip = field(default_factory=Tip)
    contact: ContactModel = field(default_factory=ContactModel)
    surface: Surface = field(default_factory=Surface)
    free_amplitude: float = _f(
        10e-9,
        "m",
        "A_f",
        "free amplitude at the drive frequency; positive and at most 10 µm (tapping-mode "
        "amplitudes are at most a few µm)",
        0.0,
        10e-6,
    )
    numerics: Numerics = field(default_factory=Numerics)
    higher_modes: tuple[tuple[float, float, float], ...] = field(default=())
    """The flexural eigenmodes beyond the first, each (frequency [Hz], stiffness [N/m],
    quality factor), in order; the first mode is ``cantilever`` (its resonance frequency,
    spring constant and quality factor).  Every surface takes them; over the point-mass
    surfaces (rigid, Kelvin-Voigt, SLS) only with the Lawson scheme (``ifrk4``)."""

    def __post_init__(self) -> None:
        _validate(self)
        modes = tuple(tuple(float(v) for v in m) for m in self.higher_modes)
        object.__setattr__(self, "higher_modes", modes)
        if len(modes) > MAX_MODES - 1:
            raise ParameterError(
                f"modes: {len(modes) + 1} given, allowed 1 to {MAX_MODES} flexural eigenmodes"
            )
        for i, m in enumerate(modes, start=2):
            if len(m) != 3 or not all(math.isfinite(v) and v > 0 for v in m):
                raise ParameterError(
                    f"mode {i} = {m!r}: must be (frequency Hz, stiffness N/m, quality), all > 0"
                )
        # the combination a kernel family implements, and no field it would ignore
        check_supported(
            self.contact.force_law, self.surface.kind, len(modes) + 1, self.numerics.scheme
        )
        check_fields(self.contact, self.surface)
        dt_hat = 2 * math.pi / self.numerics.steps_per_period
        if self.surface.kind == MAXWELL or modes:
            om_max = (
                max([self.cantilever.resonance_frequency] + [m[0] for m in modes])
                / self.cantilever.drive_frequency
            )
            if om_max * dt_hat > 1.0:
                need = math.ceil(2 * math.pi * om_max)
                raise ParameterError(
                    f"steps_per_period = {self.numerics.steps_per_period} is out of range for "
                    f"the highest mode ({om_max:.4g} × the drive frequency): allowed "
                    f"[{need}, 1e6] (one step at most 1/(2π) of that mode's period)"
                )
        if self.surface.kind == MAXWELL:
            return
        tau_hat = self.cantilever.angular_drive * self.surface.relaxation_time
        if self.surface.kind != "rigid" and tau_hat < 2.0 * dt_hat:
            raise ParameterError(
                f"relaxation_time = {self.surface.relaxation_time!r} s is out of range for "
                f"{self.numerics.steps_per_period} steps per period: allowed "
                f"[{2.0 * dt_hat / self.cantilever.angular_drive:.3g}, +inf) s "
                "(two time steps; raise steps_per_period)"
            )

    @classmethod
    def flat_fields(cls) -> dict[str, dataclasses.Field[Any]]:
        """``{flat name: field}`` of every input of :meth:`from_flat`: the fields of
        Cantilever, Tip, ContactModel, Surface, Numerics, ``free_amplitude`` and ``j0_fext``
        (the field of :class:`tapgrowth.params.Polymer`)."""
        out = {k: f for k, (_, f) in flat_fields(*_PARTS).items()}
        out["j0_fext"] = next(f for f in dataclasses.fields(Polymer) if f.name == "j0_fext")
        return out

    @classmethod
    def from_flat(cls, **values: Any) -> TappingSystem:
        """The system from flat field names (SI; choices as strings), the one constructor of the
        CLI and the sweeps.  Defaults differ from ``TappingSystem()`` in two places, the
        defaults of ``tapgrowth dynamics approach-retract``: ``drive_frequency`` is the
        resonance frequency, and the surface compliance is J0 = J0·F_ext / F_ext(a0)
        (:meth:`tapgrowth.params.Tip.compliance_from_product`) with ``j0_fext`` the paper's
        Fig. 7 value (15 nm) unless given.  ``compliance`` and ``j0_fext`` exclude each other.
        """
        values = dict(values)
        j0_fext = values.pop("j0_fext", None)
        mode_lists = [values.pop(k, None) for k in _MODE_KEYS]
        prony = {k: values.pop(k) for k in ("prony_times", "prony_moduli") if k in values}
        parts = split_flat(_PARTS, values, "the time-domain simulator")
        cant_kw = parts[Cantilever]
        higher = _modes_from_lists(mode_lists, cant_kw)
        cant_kw.setdefault(
            "drive_frequency",
            cant_kw.get("resonance_frequency", _field_default(Cantilever, "resonance_frequency")),
        )
        tip = Tip(**parts[Tip])
        surf_kw = parts[Surface]
        if "compliance" in surf_kw and j0_fext is not None:
            raise ParameterError("give compliance or j0_fext, not both")
        kind = surf_kw.get("kind", _field_default(Surface, "kind"))
        if j0_fext is not None and kind not in FIELD_READERS["compliance"]:
            raise ParameterError(
                f"j0_fext = {j0_fext!r} m: not read by kind = {kind!r} (it sets the compliance "
                f"of {', '.join(repr(k) for k in FIELD_READERS['compliance'])} only; the "
                "generalized-Maxwell surface's compliance is its Prony series)"
            )
        if "compliance" not in surf_kw and surf_kw.get("kind") != MAXWELL:
            product = _field_default(Polymer, "j0_fext") if j0_fext is None else j0_fext
            surf_kw["compliance"] = tip.compliance_from_product(
                _checked(Polymer, "j0_fext", product)
            )
        return cls(
            cantilever=Cantilever(**cant_kw),
            tip=tip,
            contact=ContactModel(**parts[ContactModel]),
            surface=Surface(**surf_kw, **prony),
            numerics=Numerics(**parts[Numerics]),
            higher_modes=higher,
            **parts[cls],
        )

    # ---- derived quantities -------------------------------------------------------------
    @property
    def frequency_ratio(self) -> float:
        """r = ω/ω0."""
        return self.cantilever.drive_frequency / self.cantilever.resonance_frequency

    @property
    def drive_force(self) -> float:
        """F_d [N] giving the free amplitude A_f at the drive frequency (Eq. 1)."""
        r = self.frequency_ratio
        q = self.cantilever.quality_factor
        return (
            self.cantilever.spring_constant
            * self.free_amplitude
            * math.sqrt((1 - r * r) ** 2 + (r / q) ** 2)
        )

    @property
    def free_phase_deg(self) -> float:
        """Phase lag of the free oscillation [deg] (90° at resonance)."""
        c = self.cantilever
        return float(np.degrees(free_phase(c.angular_drive, c.angular_resonance, c.damping_rate)))

    @property
    def force_scale(self) -> float:
        """k A_f [N]: the kernel's unit of force."""
        return self.cantilever.spring_constant * self.free_amplitude

    @property
    def energy_scale(self) -> float:
        """k A_f² [J]: the kernel's unit of energy."""
        return self.cantilever.spring_constant * self.free_amplitude**2

    def with_(self, **changes: Any) -> TappingSystem:
        """A copy with top-level fields replaced."""
        import dataclasses

        return dataclasses.replace(self, **changes)

    def kernel_args(self) -> dict[str, Any]:
        """The scaled arguments of :func:`tapgrowth.dynamics.integrator.run_segments` (the
        point-mass kernels; the generalized-Maxwell surface takes :meth:`maxwell_args`)."""
        if self.surface.kind == MAXWELL:
            raise ParameterError(
                f"kind = {MAXWELL!r}: integrated by tapgrowth.dynamics.maxwell "
                "(TappingSystem.maxwell_args), not by the point-mass kernels"
            )
        c = self.cantilever
        w = c.angular_drive
        s = self.surface
        k = c.spring_constant
        extra: dict[str, Any] = {}
        if self.higher_modes:  # rows (Ω_j, Q_j, k_1/k_j), the first mode first
            f = c.drive_frequency
            rows = [(c.resonance_frequency / f, c.quality_factor, 1.0)]
            rows += [(fr / f, q, k / km) for fr, km, q in self.higher_modes]
            extra["modes"] = np.array(rows, dtype=float)
        return {
            "law": force_law_code(self.contact.force_law),
            "c": force_coefficients(
                self.contact, self.tip, self.free_amplitude, self.force_scale, w
            ),
            "kind": SURFACE_KINDS[s.kind],
            "tau": w * s.relaxation_time,
            "jj": k * s.compliance if s.kind != "rigid" else 0.0,
            "jg": k * s.glassy_compliance if s.kind == "sls" else 0.0,
            "attract_only": SAMPLE_FORCES[s.sample_force] == 1,
            "om": 1.0 / self.frequency_ratio,
            "q": c.quality_factor,
            "fd": self.drive_force / self.force_scale,
            "scheme": self.numerics.scheme,
            **extra,
        }

    def check_run(self, protocol: str) -> None:
        """Refuse a spectroscopy ``protocol`` (:data:`~tapgrowth.dynamics.params.PROTOCOLS`)
        that the kernel family of this system does not implement (checked once before a run;
        the rest of the combination is checked on construction)."""
        check_supported(
            self.contact.force_law, self.surface.kind, self.n_modes, self.numerics.scheme, protocol
        )

    @property
    def n_modes(self) -> int:
        """The number of flexural eigenmodes (1 to 3)."""
        return 1 + len(self.higher_modes)

    def maxwell_args(self) -> dict[str, Any]:
        """The scaled arguments of :func:`tapgrowth.dynamics.maxwell.run_maxwell` (the
        generalized-Maxwell surface): the modes (Ω_j = ω_j/ω, Q_j, k_1/k_j), the drive f_d of
        the first mode, (c_e, f_a, â0) and per kept arm c_i = 16√R G_i A_f^{1/2}/(3k_1),
        w_i = G_i/(G_e + Σ G) and τ̂_i = ω τ_i."""
        c = self.cantilever
        k1 = c.spring_constant
        f = c.drive_frequency
        rows = [(c.resonance_frequency / f, c.quality_factor, 1.0)]
        rows += [(fr / f, q, k1 / k) for fr, k, q in self.higher_modes]
        taus, gs = self.surface.kept_arms()
        g = np.asarray(gs, dtype=float)
        ge = self.surface.equilibrium_modulus
        scale = 16.0 * math.sqrt(self.tip.tip_radius * self.free_amplitude) / (3.0 * k1)
        return {
            "modes": np.array(rows, dtype=float),
            "fd": self.drive_force / self.force_scale,
            "surf": (
                scale * ge,
                self.tip.force_at_contact / self.force_scale,
                self.tip.contact_distance / self.free_amplitude,
            ),
            "gc": scale * g,
            "wt": g / (ge + float(g.sum())),
            "tau_hat": c.angular_drive * np.asarray(taus, dtype=float),
        }

    def rest_state(self) -> NDArray[np.float64]:
        """The scaled state at rest over an undeformed surface: [x, x', h_v, h_g, in_contact]
        for the point-mass kernels ([x_1..x_n, x_1'..x_n', h_v, h_g, in_contact] with n > 1
        modes), [x_1..x_n, v_1..v_n, in_contact, x_b] for the generalized-Maxwell one."""
        if self.surface.kind == MAXWELL:
            return np.zeros(2 * self.n_modes + 2)
        return np.zeros(2 * self.n_modes + 3)

    def free_state(self, amplitude: float | None = None) -> NDArray[np.float64]:
        """Scaled state (:meth:`rest_state`'s layout) at u = 0 of the free steady oscillation
        x = a cos(u − φ) of the first mode (a = 1, i.e. A_f, by default; the higher modes, not
        driven, at rest), out of contact (``in_contact`` = 0: the JKR neck state carried by
        the integrator)."""
        a = 1.0 if amplitude is None else amplitude / self.free_amplitude
        phi = math.radians(self.free_phase_deg)
        x, v = a * math.cos(-phi), -a * math.sin(-phi)
        if self.surface.kind == MAXWELL or self.higher_modes:
            st = self.rest_state()
            st[0], st[self.n_modes] = x, v
            return st
        return np.array([x, v, 0.0, 0.0, 0.0])

    def describe(self) -> dict[str, dict[str, Any]]:
        """Flat ``{name: {value, unit, symbol, doc}}`` of all inputs."""
        out: dict[str, dict[str, Any]] = {}
        for part in (self.cantilever, self.tip, self.contact, self.surface, self.numerics):
            out.update(describe(part))
        out["free_amplitude"] = {
            "value": self.free_amplitude,
            "unit": "m",
            "symbol": "A_f",
            "doc": "free amplitude at the drive frequency",
        }
        return out


_PARTS: tuple[type, ...] = (Cantilever, Tip, ContactModel, Surface, Numerics, TappingSystem)

# the flat names of the mode lists (frequency [Hz], stiffness [N/m], quality), first mode first
_MODE_KEYS = ("mode_frequency", "mode_stiffness", "mode_quality")
_MODE_REPLACES = ("resonance_frequency", "spring_constant", "quality_factor")


def _modes_from_lists(
    lists: list[Any], cant_kw: dict[str, Any]
) -> tuple[tuple[float, float, float], ...]:
    """The higher modes from the lists of :data:`_MODE_KEYS` (all three or none, of one
    length 1 to 3); the first mode's entries go into ``cant_kw`` in place of
    resonance_frequency, spring_constant and quality_factor."""
    given_lists = [None if v is None else [float(x) for x in v] for v in lists]
    if all(v is None for v in given_lists):
        return ()
    if any(v is None for v in given_lists):
        raise ParameterError(
            "mode_frequency, mode_stiffness and mode_quality: give all three lists or none"
        )
    lens = {len(v) for v in given_lists if v is not None}
    n = lens.pop() if len(lens) == 1 else -1
    if not 1 <= n <= MAX_MODES:
        raise ParameterError(
            "mode_frequency, mode_stiffness, mode_quality: lists of one length, 1 to "
            f"{MAX_MODES} modes; got lengths {[len(v) for v in given_lists if v is not None]}"
        )
    for key, repl, vals in zip(_MODE_KEYS, _MODE_REPLACES, given_lists, strict=True):
        if repl in cant_kw:
            raise ParameterError(f"give {key} or {repl}, not both")
        assert vals is not None
        cant_kw[repl] = vals[0]
    f, k, q = (v for v in given_lists if v is not None)
    return tuple((f[i], k[i], q[i]) for i in range(1, n))


def _field(cls: type, name: str) -> dataclasses.Field[Any]:
    return next(f for f in dataclasses.fields(cls) if f.name == name)


def _field_default(cls: type, name: str) -> Any:
    return _field(cls, name).default


def _checked(cls: type, name: str, value: Any) -> Any:
    from tapgrowth.params import check_field

    return check_field(_field(cls, name), value)


@dataclass(frozen=True)
class DistanceRange:
    """The rest-position distances of a stepwise approach-retract curve (SI).

    Defaults: from A_f + 12 nm down to A_f − 4 nm in steps of 0.5 nm, relative to the free
    amplitude of the system (:meth:`resolve`); written here once for the CLI and the sweeps.
    """

    zc_start: float | None = _f(
        None,
        "m",
        "z_c",
        "first rest-position distance (None: A_f + 12 nm); within ±1 mm (a z piezo range)",
        -1e-3,
        1e-3,
    )
    zc_stop: float | None = _f(
        None,
        "m",
        "z_c",
        "turning distance (None: A_f − 4 nm); within ±1 mm (a z piezo range)",
        -1e-3,
        1e-3,
    )
    zc_step: float = _f(
        0.5e-9,
        "m",
        "Δz_c",
        "distance step; positive and at most 1 mm (a z piezo range)",
        0.0,
        1e-3,
    )

    def __post_init__(self) -> None:
        _validate(self)

    def resolve(self, free_amplitude: float) -> tuple[float, float, float]:
        """``(start, stop, step)`` [m] with the defaults taken relative to ``free_amplitude``."""
        start = free_amplitude + ZC_ABOVE_AMPLITUDE if self.zc_start is None else self.zc_start
        stop = free_amplitude - ZC_BELOW_AMPLITUDE if self.zc_stop is None else self.zc_stop
        return start, stop, self.zc_step
