"""Linear viscoelastic materials as discrete (Prony) spectra, their interconversion and WLF.

Two descriptions of the same linear solid (Tschoegl, *The Phenomenological Theory of Linear
Viscoelastic Behavior*, Springer 1989, ch. 3-4; Ferry, *Viscoelastic Properties of Polymers*,
3rd ed., ch. 3):

- :class:`RelaxationSpectrum` — the generalized Maxwell model, relaxation modulus
  G(t) = G_e + Σ G_i exp(−t/τ_i) [Pa];
- :class:`CreepSpectrum` — the generalized Kelvin-Voigt model, creep compliance
  J(t) = J_g + Σ J_i [1 − exp(−t/λ_i)] + φ t [1/Pa] (φ = 1/η_0 a steady flow, 0 for a solid).

The paper's polymer (Eq. 9, a Kelvin-Voigt solid J(t) = J_0 [1 − exp(−t/τ_N)]) is the
one-element creep spectrum with J_g = 0 (:meth:`CreepSpectrum.kelvin_voigt`).

Interconversion is exact for a discrete spectrum, through the Laplace domain: with
Q(s) = s Ĝ(s) = G_e + Σ G_i τ_i s/(1 + τ_i s) and P(s) = s Ĵ(s) = J_g + Σ J_i/(1 + λ_i s) + φ/s,
P(s) Q(s) = 1 (Tschoegl Eq. 4.1-14).  Q is increasing between its poles −1/τ_i, so each gap
between consecutive poles holds exactly one root (and the gap (−1/τ_max, 0) one more when
G_e > 0): the retardation times λ_j = −1/s_j interlace the relaxation times, and the creep
amplitudes are the residues of 1/Q, J_j = 1/(λ_j Σ_i G_i τ_i/(λ_j − τ_i)²).  The roots are
found by bracketed Brent iteration in ln λ (each bracket is a gap between poles).

Time-temperature superposition (:class:`WLF`): τ_i(T) = a_T τ_i(T_ref),
log10 a_T = −C_1 (T − T_ref)/(C_2 + T − T_ref) (Williams, Landel, Ferry, J. Am. Chem. Soc. 77,
3701 (1955)).

Spectra are read from the two-column text files of the tapping-mode literature
(:func:`read_prony_file`: τ_i [s], G_i [Pa], whitespace separated, ``#`` comments), e.g. the
polyisobutylene spectrum of López-Guerra and Solares (``tests/data/prony/PIB.txt``).
"""

from __future__ import annotations

import itertools
import math
import os
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from tapgrowth.errors import DataError, DomainError, ParameterError

__all__ = [
    "SPECTRUM_FILE_OPTIONS",
    "SPECTRUM_OPTIONS",
    "WLF",
    "CreepSpectrum",
    "RelaxationSpectrum",
    "load_spectrum",
    "read_creep_file",
    "read_prony_file",
    "roots_between_poles",
]

_BRACKET = 1e-13  # offset of a root bracket from a pole, relative to the gap in ln x
_RTOL = 4.0 * np.finfo(float).eps  # the smallest relative tolerance brentq accepts


def _canonical(
    name: str, amplitudes: Sequence[float], times: Sequence[float]
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Validated (amplitudes, times) as float tuples sorted by time; raises ParameterError."""
    a = np.asarray(amplitudes, dtype=float).ravel()
    t = np.asarray(times, dtype=float).ravel()
    if a.shape != t.shape:
        raise ParameterError(
            f"{name}: {a.size} amplitudes but {t.size} times; give one time per element"
        )
    if not np.all(np.isfinite(t)) or np.any(t <= 0):
        raise ParameterError(f"{name}: times must be finite and > 0 s, got {t.tolist()}")
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ParameterError(f"{name}: amplitudes must be finite and >= 0, got {a.tolist()}")
    order = np.argsort(t, kind="stable")
    t, a = t[order], a[order]
    if np.any(np.diff(t) == 0):
        raise ParameterError(f"{name}: times must be distinct, got {t.tolist()}")
    return tuple(float(x) for x in a), tuple(float(x) for x in t)


def _scalar(name: str, value: float) -> float:
    v = float(value)
    if not math.isfinite(v) or v < 0:
        raise ParameterError(f"{name} must be finite and >= 0, got {value!r}")
    return v


def _root_in_gap(
    f: Callable[[float], float], lo: float, hi: float, hi_is_pole: bool = True
) -> float:
    """The root of ``f`` between ``lo`` and ``hi`` (0 < lo < hi, f of opposite signs near the
    two ends), by Brent's method in v = ln(x/lo), so that a root close to ``lo`` keeps its
    relative precision."""

    from scipy.optimize import brentq  # here, not at import: scipy.optimize costs 0.4 s

    def g(v: float) -> float:
        return f(lo * math.exp(v))

    width = math.log(hi / lo)
    a, b = _BRACKET * width, width * (1.0 - _BRACKET) if hi_is_pole else width
    while g(a) * g(b) > 0 and a > 1e-300:  # a root closer to a pole than the bracket
        a *= 1e-3
    return lo * math.exp(brentq(g, a, b, xtol=1e-300, rtol=_RTOL, maxiter=500))


def roots_between_poles(
    f: Callable[[float], float], poles: NDArray[np.float64], last_open: bool
) -> NDArray[np.float64]:
    """Roots in x of the monotone-between-poles function ``f`` (a callable of x > 0), one in
    each gap (poles[k], poles[k+1]) and, when ``last_open``, one above poles[-1] (searched up
    to where f changes sign)."""
    roots = [_root_in_gap(f, float(lo), float(hi)) for lo, hi in itertools.pairwise(poles)]
    if last_open:
        lo = float(poles[-1])
        hi = 2.0 * lo
        while f(hi) * f(lo * (1.0 + _BRACKET)) >= 0:
            hi *= hi / lo
            if not math.isfinite(hi):  # pragma: no cover - f changes sign for a valid spectrum
                raise DomainError("no root above the longest time (degenerate spectrum)")
        roots.append(_root_in_gap(f, lo, hi, hi_is_pole=False))
    return np.asarray(roots, dtype=float)


@dataclass(frozen=True)
class RelaxationSpectrum:
    """Generalized Maxwell model: G(t) = G_e + Σ G_i exp(−t/τ_i) for t ≥ 0 [Pa]
    (Tschoegl Eq. 3.4-14).

    Elements are stored sorted by relaxation time.  G_e = 0 is a fluid (its creep compliance
    flows, :attr:`CreepSpectrum.fluidity` > 0).
    """

    moduli: tuple[float, ...]
    """G_i [Pa], each ≥ 0 and finite."""
    times: tuple[float, ...]
    """τ_i [s], each > 0, distinct."""
    equilibrium_modulus: float = 0.0
    """G_e [Pa] ≥ 0: the modulus left after every element has relaxed."""

    def __post_init__(self) -> None:
        a, t = _canonical("relaxation spectrum", self.moduli, self.times)
        object.__setattr__(self, "moduli", a)
        object.__setattr__(self, "times", t)
        object.__setattr__(
            self, "equilibrium_modulus", _scalar("equilibrium_modulus", self.equilibrium_modulus)
        )
        if not a and self.equilibrium_modulus == 0.0:
            raise ParameterError("relaxation spectrum: no element and G_e = 0 (no material)")
        if self.equilibrium_modulus == 0.0 and not any(a):
            raise ParameterError(
                "relaxation spectrum: every G_i is 0 and G_e = 0 (no material); give a "
                "non-zero modulus"
            )

    @classmethod
    def standard_linear_solid(
        cls, equilibrium_modulus: float, glassy_modulus: float, relaxation_time: float
    ) -> RelaxationSpectrum:
        """Zener solid: G(t) = G_e + (G_g − G_e) exp(−t/τ) [Pa] (Tschoegl Eq. 3.4-9)."""
        if glassy_modulus < equilibrium_modulus:
            raise ParameterError(
                f"glassy_modulus {glassy_modulus!r} Pa must be >= equilibrium_modulus "
                f"{equilibrium_modulus!r} Pa"
            )
        return cls((glassy_modulus - equilibrium_modulus,), (relaxation_time,), equilibrium_modulus)

    @classmethod
    def from_file(
        cls, path: str | os.PathLike[str], equilibrium_modulus: float = 0.0
    ) -> RelaxationSpectrum:
        """Read a two-column Prony file (τ_i [s], G_i [Pa]); see :func:`read_prony_file`."""
        return read_prony_file(path, equilibrium_modulus)

    @property
    def glassy_modulus(self) -> float:
        """G_g = G(0) = G_e + Σ G_i [Pa]."""
        return self.equilibrium_modulus + math.fsum(self.moduli)

    def modulus(self, t: ArrayLike) -> NDArray[np.float64]:
        """G(t) [Pa] at times t [s] ≥ 0."""
        tt = np.asarray(t, dtype=float)
        g = np.asarray(self.moduli)
        tau = np.asarray(self.times)
        return np.asarray(self.equilibrium_modulus + np.exp(-tt[..., None] / tau) @ g, dtype=float)

    def complex_modulus(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """G*(ω) = G' + i G'' = G_e + Σ G_i iωτ_i/(1 + iωτ_i) [Pa] at angular frequency ω
        [rad/s] (Tschoegl Eq. 4.4-10)."""
        w = np.asarray(omega, dtype=float)[..., None]
        tau = np.asarray(self.times)
        iwt = 1j * w * tau
        return np.asarray(
            self.equilibrium_modulus + (iwt / (1.0 + iwt)) @ np.asarray(self.moduli),
            dtype=complex,
        )

    def laplace(self, s: complex) -> complex:
        """s Ĝ(s) = G_e + Σ G_i τ_i s/(1 + τ_i s) [Pa] (the Carson transform)."""
        tau = np.asarray(self.times)
        return complex(
            self.equilibrium_modulus + np.sum(np.asarray(self.moduli) * tau * s / (1 + tau * s))
        )

    def shifted(self, shift_factor: float) -> RelaxationSpectrum:
        """The spectrum with every τ_i multiplied by ``shift_factor`` a_T > 0 (time-temperature
        superposition, moduli unchanged)."""
        if not (math.isfinite(shift_factor) and shift_factor > 0):
            raise ParameterError(f"shift_factor must be finite and > 0, got {shift_factor!r}")
        return RelaxationSpectrum(
            self.moduli, tuple(t * shift_factor for t in self.times), self.equilibrium_modulus
        )

    def to_creep(self) -> CreepSpectrum:
        """The exact creep compliance of this solid (roots and residues of 1/(s Ĝ(s))).

        G_e > 0 gives as many retardation elements as relaxation elements, J_g = 1/G_g and
        J_g + Σ J_j = 1/G_e; G_e = 0 gives one element fewer and the flow φ = 1/Σ G_i τ_i.
        """
        keep = [(g, t) for g, t in zip(self.moduli, self.times, strict=True) if g > 0]
        if not keep:  # a purely elastic solid
            return CreepSpectrum((), (), 1.0 / self.equilibrium_modulus)
        g = np.array([k[0] for k in keep])
        tau = np.array([k[1] for k in keep])
        ge = self.equilibrium_modulus
        gt = g * tau

        def q(lam: float) -> float:  # Q(−1/λ) = G_e − Σ G_i τ_i/(λ − τ_i)
            return float(ge - np.sum(gt / (lam - tau)))

        lam = roots_between_poles(q, tau, last_open=ge > 0)
        dq = np.array([np.sum(gt / (x - tau) ** 2) for x in lam])
        jj = 1.0 / (lam * dq)
        fluidity = 0.0 if ge > 0 else 1.0 / math.fsum(gt)
        return CreepSpectrum(tuple(jj), tuple(lam), 1.0 / (ge + math.fsum(g)), fluidity)


@dataclass(frozen=True)
class CreepSpectrum:
    """Generalized Kelvin-Voigt model: J(t) = J_g + Σ J_i [1 − exp(−t/λ_i)] + φ t for t ≥ 0
    [1/Pa] (Tschoegl Eq. 3.4-15).

    The same class holds a *local* compliance in m/N (J_0 = 1/(G_0 Φ), Eq. 8) or a product
    J·F in m (the growth models' input): :meth:`scaled` changes the unit.  Elements are stored
    sorted by retardation time.
    """

    compliances: tuple[float, ...]
    """J_i [1/Pa] (or m/N, m after :meth:`scaled`), each ≥ 0 and finite."""
    times: tuple[float, ...]
    """λ_i [s], retardation times, each > 0, distinct."""
    glassy_compliance: float = 0.0
    """J_g [1/Pa] ≥ 0: the instantaneous compliance (0 for Kelvin-Voigt elements only)."""
    fluidity: float = 0.0
    """φ = 1/η_0 [1/(Pa s)] ≥ 0: steady flow (0 for a solid)."""

    def __post_init__(self) -> None:
        a, t = _canonical("creep spectrum", self.compliances, self.times)
        object.__setattr__(self, "compliances", a)
        object.__setattr__(self, "times", t)
        object.__setattr__(
            self, "glassy_compliance", _scalar("glassy_compliance", self.glassy_compliance)
        )
        object.__setattr__(self, "fluidity", _scalar("fluidity", self.fluidity))
        if not a and self.glassy_compliance == 0.0 and self.fluidity == 0.0:
            raise ParameterError("creep spectrum: no element, J_g = 0 and φ = 0 (rigid)")
        if self.glassy_compliance == 0.0 and self.fluidity == 0.0 and not any(a):
            raise ParameterError(
                "creep spectrum: every J_i is 0, J_g = 0 and φ = 0 (rigid); give a non-zero "
                "compliance"
            )

    @classmethod
    def kelvin_voigt(cls, compliance: float, relaxation_time: float) -> CreepSpectrum:
        """The paper's solid, Eq. 9: J(t) = J_0 [1 − exp(−t/τ_N)]."""
        return cls((compliance,), (relaxation_time,))

    @classmethod
    def standard_linear_solid(
        cls, glassy_compliance: float, equilibrium_compliance: float, retardation_time: float
    ) -> CreepSpectrum:
        """J(t) = J_g + (J_e − J_g)(1 − exp(−t/λ)) (as
        :func:`tapgrowth.physics.sls_creep_compliance`)."""
        if equilibrium_compliance < glassy_compliance:
            raise ParameterError(
                f"equilibrium_compliance {equilibrium_compliance!r} must be >= "
                f"glassy_compliance {glassy_compliance!r}"
            )
        return cls(
            (equilibrium_compliance - glassy_compliance,), (retardation_time,), glassy_compliance
        )

    @property
    def equilibrium_compliance(self) -> float:
        """J_e = J_g + Σ J_i [1/Pa] (infinite for a fluid)."""
        if self.fluidity > 0:
            return math.inf
        return self.glassy_compliance + math.fsum(self.compliances)

    @property
    def mean_retardation_time(self) -> float:
        """Σ J_i λ_i / Σ J_i [s]: the retardation times' compliance-weighted mean (the time
        that :class:`tapgrowth.params.SpectrumPolymer` sets to its ``relaxation_time``);
        ParameterError for a spectrum without an element."""
        if not self.compliances:
            raise ParameterError("creep spectrum: no retardation element, no mean time")
        total = math.fsum(self.compliances)
        return math.fsum(j * t for j, t in zip(self.compliances, self.times, strict=True)) / total

    def compliance(self, t: ArrayLike) -> NDArray[np.float64]:
        """J(t) at times t [s] ≥ 0."""
        tt = np.asarray(t, dtype=float)
        lam = np.asarray(self.times)
        return np.asarray(
            self.glassy_compliance
            + (-np.expm1(-tt[..., None] / lam)) @ np.asarray(self.compliances)
            + self.fluidity * tt,
            dtype=float,
        )

    def complex_compliance(self, omega: ArrayLike) -> NDArray[np.complex128]:
        """J*(ω) = J_g + Σ J_i/(1 + iωλ_i) − iφ/ω at ω [rad/s] > 0 (Tschoegl Eq. 4.4-11);
        J* G* = 1."""
        w = np.asarray(omega, dtype=float)
        lam = np.asarray(self.times)
        return np.asarray(
            self.glassy_compliance
            + (1.0 / (1.0 + 1j * w[..., None] * lam)) @ np.asarray(self.compliances)
            - 1j * self.fluidity / w,
            dtype=complex,
        )

    def laplace(self, s: complex) -> complex:
        """s Ĵ(s) = J_g + Σ J_i/(1 + λ_i s) + φ/s (the Carson transform)."""
        lam = np.asarray(self.times)
        return complex(
            self.glassy_compliance
            + np.sum(np.asarray(self.compliances) / (1 + lam * s))
            + self.fluidity / s
        )

    def scaled(self, factor: float) -> CreepSpectrum:
        """Every compliance multiplied by ``factor`` > 0: 1/Φ gives the local compliance
        1/(GΦ) in m/N (Eq. 8), then F_ext the product J·F_ext in m."""
        if not (math.isfinite(factor) and factor > 0):
            raise ParameterError(f"factor must be finite and > 0, got {factor!r}")
        return CreepSpectrum(
            tuple(c * factor for c in self.compliances),
            self.times,
            self.glassy_compliance * factor,
            self.fluidity * factor,
        )

    def shifted(self, shift_factor: float) -> CreepSpectrum:
        """Every λ_i multiplied by a_T > 0 and φ divided by it (time-temperature
        superposition: J(t; T) = J(t/a_T; T_ref))."""
        if not (math.isfinite(shift_factor) and shift_factor > 0):
            raise ParameterError(f"shift_factor must be finite and > 0, got {shift_factor!r}")
        return CreepSpectrum(
            self.compliances,
            tuple(t * shift_factor for t in self.times),
            self.glassy_compliance,
            self.fluidity / shift_factor,
        )

    def to_relaxation(self) -> RelaxationSpectrum:
        """The exact relaxation modulus (roots and residues of 1/(s Ĵ(s))).

        Needs J_g > 0: a Kelvin-Voigt element alone (J_g = 0) has an infinite glassy modulus,
        a Dirac term η δ(t) in G(t) that no Prony series holds (raises DomainError).
        """
        if self.glassy_compliance == 0.0:
            raise DomainError(
                "creep spectrum with glassy_compliance J_g = 0 (Kelvin-Voigt elements): its "
                "relaxation modulus has a Dirac term, no Prony series; give J_g > 0"
            )
        keep = [(c, t) for c, t in zip(self.compliances, self.times, strict=True) if c > 0]
        jg, phi = self.glassy_compliance, self.fluidity
        if not keep:
            if phi == 0.0:
                return RelaxationSpectrum((), (), 1.0 / jg)
            return RelaxationSpectrum((1.0 / jg,), (1.0 / (phi * (1.0 / jg)),), 0.0)
        j = np.array([k[0] for k in keep])
        lam = np.array([k[1] for k in keep])

        def p(tau: float) -> float:  # P(−1/τ) = J_g + Σ J_j τ/(τ − λ_j) − φ τ
            return float(jg + np.sum(j * tau / (tau - lam)) - phi * tau)

        # one root below the shortest λ (P from J_g > 0 at τ → 0 to −∞), one per gap, and one
        # above the longest λ when φ > 0
        lam0 = float(lam[0])
        lo = lam0 * 0.5
        while p(lo) <= 0:
            lo *= 0.5
        # x -> lam0 lo / x puts the pole at the lower end of the gap (relative precision there)
        first = lam0 * lo / _root_in_gap(lambda x: p(lam0 * lo / x), lo, lam0, hi_is_pole=False)
        rest = roots_between_poles(p, lam, last_open=phi > 0)
        tau = np.concatenate([[first], rest])
        dp = np.array([np.sum(j * lam / (x - lam) ** 2) + phi for x in tau])
        g = 1.0 / (tau * dp)
        ge = 0.0 if phi > 0 else 1.0 / (jg + math.fsum(j))
        return RelaxationSpectrum(tuple(g), tuple(tau), ge)


# the largest log10 a_T shift_factor returns (10^308 is below the largest float, 1.8e308)
_LOG10_MAX = 308


@dataclass(frozen=True)
class WLF:
    """Williams-Landel-Ferry shift: log10 a_T = −C_1 (T − T_ref)/(C_2 + T − T_ref)
    (Williams, Landel, Ferry 1955; Ferry ch. 11).  With T_ref = T_g the 'universal'
    constants are C_1 = 17.44, C_2 = 51.6 K."""

    c1: float
    """C_1 [1] (dimensionless, > 0)."""
    c2: float
    """C_2 [K] > 0."""
    reference_temperature: float
    """T_ref [K] > 0: the temperature at which the spectrum was measured."""

    def __post_init__(self) -> None:
        for name in ("c1", "c2", "reference_temperature"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise ParameterError(f"WLF {name} must be finite and > 0, got {v!r}")

    @classmethod
    def parse(cls, text: str) -> WLF:
        """``"C1,C2,T_REF"`` (C_2 and T_ref in K, plain numbers) as a WLF; ParameterError
        naming the text otherwise."""
        parts = [x.strip() for x in str(text).split(",")]
        try:
            c1, c2, tref = (float(x) for x in parts)
        except ValueError:
            raise ParameterError(
                f"wlf = {text!r}: must be three numbers C1,C2,T_REF (C2 and T_REF in K), "
                "e.g. 17.44,51.6,200"
            ) from None
        return cls(c1, c2, tref)

    @classmethod
    def universal(cls, glass_temperature: float) -> WLF:
        """The universal constants C_1 = 17.44, C_2 = 51.6 K at T_ref = T_g (Ferry Eq. 11-21)."""
        return cls(17.44, 51.6, glass_temperature)

    def log10_shift(self, temperature: float) -> float:
        """log10 a_T at ``temperature`` [K]; DomainError at or below T_ref − C_2."""
        dt = temperature - self.reference_temperature
        if not (math.isfinite(temperature) and self.c2 + dt > 0):
            raise DomainError(
                f"WLF shift at T = {temperature!r} K: needs T > T_ref − C_2 = "
                f"{self.reference_temperature - self.c2!r} K"
            )
        return -self.c1 * dt / (self.c2 + dt)

    def shift_factor(self, temperature: float) -> float:
        """a_T = τ(T)/τ(T_ref) at ``temperature`` [K]; DomainError where a_T exceeds the
        floating-point range (log10 a_T > 308, just above T_ref − C_2), naming the lowest
        temperature it allows: log10 a_T = L at T − T_ref = −L C_2/(C_1 + L)."""
        log10 = self.log10_shift(temperature)
        if log10 > _LOG10_MAX:
            lowest = self.reference_temperature - _LOG10_MAX * self.c2 / (self.c1 + _LOG10_MAX)
            raise DomainError(
                f"WLF shift at T = {temperature!r} K: a_T = 10^{log10:.0f} is beyond the "
                f"floating-point range; allowed T >= {lowest:.9g} K (a_T = 10^{_LOG10_MAX})"
            )
        return float(10.0**log10)


def _two_columns(name: str, what: str) -> NDArray[np.float64]:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # an empty file: reported below
            data = np.loadtxt(name, comments="#", ndmin=2, dtype=float)
    except OSError as exc:
        raise DataError(f"{name}: cannot read ({exc.strerror or exc})") from None
    except ValueError as exc:
        raise DataError(f"{name}: not two numeric columns ({exc})") from None
    if data.size == 0:
        raise DataError(f"{name}: no element (expected lines '{what}')")
    if data.shape[1] != 2:
        raise DataError(f"{name}: {data.shape[1]} columns, expected 2 ({what})")
    return np.asarray(data, dtype=np.float64)


def read_creep_file(path: str | os.PathLike[str], glassy_compliance: float = 0.0) -> CreepSpectrum:
    """Read a two-column creep (retardation) spectrum: λ_i [s] and J_i [1/Pa] per line,
    whitespace separated, ``#`` comments; J_g [1/Pa] is given here.  Raises DataError
    naming the file."""
    name = os.fspath(path)
    data = _two_columns(name, "lambda_i [s], J_i [1/Pa]")
    try:
        return CreepSpectrum(tuple(data[:, 1]), tuple(data[:, 0]), glassy_compliance)
    except ParameterError as exc:
        raise DataError(f"{name}: {exc}") from None


#: the options that give a growth model's polymer a spectrum, as ``tapgrowth simulate`` flags
#: (``--prony``...) and sweep ``[options]``, with the SI unit of a value (None: a text), in
#: the order of :func:`load_spectrum`'s arguments, then the WLF shift ``"C1,C2,T_REF"``
SPECTRUM_OPTIONS: dict[str, str | None] = {
    "prony": None,
    "equilibrium_modulus": "Pa",
    "creep_spectrum": None,
    "glassy_compliance": "1/Pa",
    "wlf": None,
}
#: the :data:`SPECTRUM_OPTIONS` whose value is a file name (a sweep's hash covers its content)
SPECTRUM_FILE_OPTIONS: tuple[str, ...] = ("prony", "creep_spectrum")


def load_spectrum(
    prony: str | os.PathLike[str] | None = None,
    equilibrium_modulus: float = 0.0,
    creep: str | os.PathLike[str] | None = None,
    glassy_compliance: float = 0.0,
) -> CreepSpectrum | None:
    """The creep spectrum of a relaxation file (``prony``: τ_i, G_i, with G_e; converted
    exactly, :meth:`RelaxationSpectrum.to_creep`) or of a creep file (``creep``: λ_i, J_i,
    with J_g); None when neither is given, ParameterError when both are, or when G_e or J_g
    is given (non-zero) without its file, which would ignore it (the options of
    ``tapgrowth simulate``, ``tapgrowth fit`` and of the sweeps)."""
    if prony is not None and creep is not None:
        raise ParameterError("give a relaxation spectrum (--prony) or a creep spectrum, not both")
    if prony is None and equilibrium_modulus != 0.0:
        raise ParameterError(
            f"equilibrium_modulus = {equilibrium_modulus!r} Pa: G_e of a relaxation spectrum, "
            "only with --prony"
        )
    if creep is None and glassy_compliance != 0.0:
        raise ParameterError(
            f"glassy_compliance = {glassy_compliance!r} 1/Pa: J_g of a creep spectrum, only with "
            "--creep-spectrum"
        )
    if prony is not None:
        return read_prony_file(prony, equilibrium_modulus).to_creep()
    if creep is not None:
        return read_creep_file(creep, glassy_compliance)
    return None


def read_prony_file(
    path: str | os.PathLike[str], equilibrium_modulus: float = 0.0
) -> RelaxationSpectrum:
    """Read a two-column Prony spectrum: τ_i [s] and G_i [Pa] per line, whitespace separated,
    ``#`` comments (the format of the tapping-mode literature, e.g. PIB.txt).  G_e [Pa] is not
    in the file and is given here.  Raises DataError naming the file."""
    name = os.fspath(path)
    data = _two_columns(name, "tau_i [s], G_i [Pa]")
    try:
        return RelaxationSpectrum(tuple(data[:, 1]), tuple(data[:, 0]), equilibrium_modulus)
    except ParameterError as exc:
        raise DataError(f"{name}: {exc}") from None
