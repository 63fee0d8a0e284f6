"""ZMP preview control on the cart-table model (Kajita et al., ICRA 2003).

The labels (C1)–(C5) below are this module's; the gain formulas are those
the paper takes from Katayama et al. (Int. J. Control 41(3), 1985).

The cart-table model is a point mass at the constant height ``z_c`` [m]
moving on a massless table; its ZMP is

    p = x − (z_c / g) ẍ                                        (C1)

With the jerk ``u = d³x/dt³`` as input and the sampling time ``dt`` [s], the
discrete system is

    x(k+1) = A x(k) + b u(k),   p(k) = c x(k),
    x = (x, ẋ, ẍ),  A = [[1, dt, dt²/2], [0, 1, dt], [0, 0, 1]],
    b = (dt³/6, dt²/2, dt),  c = (1, 0, −z_c/g).               (C2)

The servo controller minimises (Katayama's incremental form)

    J = Σ_i  Q_e e(i)² + Δx(i)ᵀ Q_x Δx(i) + R Δu(i)²,   e = p − p_ref,      (C3)

over the augmented state X̃ = (e, Δx) with Ã = [[1, cA], [0, A]],
b̃ = (cb, b), Ĩ = (1, 0, 0, 0), F̃ = (cA; A).  With P the solution of the
discrete algebraic Riccati equation of (Ã, b̃, Q̃ = diag(Q_e, Q_x), R) and
s = R + b̃ᵀ P b̃, the optimal input is

    u(k) = −G_I Σ_{i=0..k} e(i) − G_x x(k) − Σ_{j=1..N_L} G_p(j) p_ref(k+j),   (C4)

    G_I = b̃ᵀ P Ĩ / s,   G_x = b̃ᵀ P F̃ / s,
    G_p(1) = −G_I,  X(1) = −Ã_cᵀ P Ĩ,  G_p(j) = b̃ᵀ X(j−1) / s,  X(j) = Ã_cᵀ X(j−1),
    Ã_c = Ã − b̃ b̃ᵀ P Ã / s.                                   (C5)

:func:`preview_gains` computes and caches these gains once per
``(dt, z_c, Q_e, Q_x, R, horizon)``; :func:`simulate` runs the closed loop
over a whole reference (any number of axes at once) without a Python loop
over the samples, :func:`simulate_loop` is the sample-by-sample form of the
same law kept as a cross-check.  Lengths are in metres, times in seconds.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gait_designer.planners.errors import ParamError
from gait_designer.robots import GRAVITY  # [m/s²], the default g of (C1)–(C2)

DEFAULT_HORIZON = 1.6  # [s], the preview time of Kajita et al. 2003
DEFAULT_Q_E = 1.0  # [1/m²], the weight on the ZMP error
DEFAULT_R = 1e-6  # [s⁶/m²] with Q_e = 1: the weights of Kajita et al. 2003 (HRP-2, z_c = 0.814 m, dt = 5 ms)
_MODAL_COND_MAX = 1e7  # [-] condition number of the eigenbasis above which the loop is simulated sample by sample


@dataclass(frozen=True)
class CartTable:
    """The discrete cart-table model (C2): ``A`` (3,3), ``b`` (3,), ``c`` (3,)."""

    dt: float
    com_height: float
    gravity: float
    A: np.ndarray
    b: np.ndarray
    c: np.ndarray


@dataclass(frozen=True)
class PreviewGains:
    """The optimal preview servo gains of (C4)–(C5) for one cart-table model.

    ``G_I`` integral gain [m/s³ per m·sample], ``G_x`` (3,) state feedback,
    ``G_p`` (N_L,) preview gains on ``p_ref(k+1) ... p_ref(k+N_L)``, ``P`` (4,4)
    the Riccati solution of the augmented system, ``closed_loop`` (4,4) the
    closed-loop matrix of the state ζ(k) = ``(Σ_{i<k} e(i), x(k))`` and
    ``closed_loop_input`` (4,2) how ``(p_ref(k), f(k))`` drive it, with
    f(k) = −Σ_j G_p(j) p_ref(k+j).
    """

    model: CartTable
    q_e: float
    q_x: float
    r: float
    horizon: float
    P: np.ndarray
    G_I: float
    G_x: np.ndarray
    G_p: np.ndarray
    closed_loop: np.ndarray
    closed_loop_input: np.ndarray

    @property
    def n_preview(self) -> int:
        """Number of preview samples N_L."""
        return int(self.G_p.shape[0])

    @property
    def dt(self) -> float:
        """Sampling time [s]."""
        return self.model.dt

    @property
    def com_height(self) -> float:
        """COG height z_c [m]."""
        return self.model.com_height


@dataclass(frozen=True)
class PreviewResult:
    """Closed-loop trajectories, (N,) or (N,K) like the reference: position ``x`` [m],
    velocity ``dx`` [m/s], acceleration ``ddx`` [m/s²], cart-table ZMP ``zmp`` [m],
    jerk input ``jerk`` [m/s³]."""

    x: np.ndarray
    dx: np.ndarray
    ddx: np.ndarray
    zmp: np.ndarray
    jerk: np.ndarray


def cart_table(dt: float, com_height: float, gravity: float = GRAVITY) -> CartTable:
    """The discrete cart-table model with the jerk as input (C2); ``dt`` [s], ``com_height`` [m]."""
    _check_positive(dt=dt, com_height=com_height, gravity=gravity)
    A = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt ** 3 / 6.0, dt * dt / 2.0, dt])
    c = np.array([1.0, 0.0, -com_height / gravity])
    for a in (A, b, c):
        a.setflags(write=False)
    return CartTable(float(dt), float(com_height), float(gravity), A, b, c)


def preview_gains(dt: float, com_height: float, *, horizon: float = DEFAULT_HORIZON, q_e: float = DEFAULT_Q_E,
                  r: float = DEFAULT_R, q_x: float = 0.0, gravity: float = GRAVITY) -> PreviewGains:
    """The optimal preview gains (C4)–(C5), computed once and cached.

    ``dt`` sampling time [s], ``com_height`` z_c [m], ``horizon`` preview time
    [s] (N_L = round(horizon/dt) samples), ``q_e`` weight on the ZMP error
    [1/m²], ``r`` weight on the jerk increment [s⁶/m²], ``q_x`` weight on the
    state increments (a scalar times the identity; Kajita et al. use 0).  Only the
    ratio r/q_e shapes the response.  The same arguments return the same object.
    """
    _check_positive(dt=dt, com_height=com_height, horizon=horizon, q_e=q_e, r=r, gravity=gravity)
    if not (math.isfinite(q_x) and q_x >= 0):
        raise ParamError(f"q_x={q_x!r}: expected a finite number >= 0")
    if round(horizon / dt) < 1:
        raise ParamError(f"preview horizon {horizon:g} s is shorter than one time step ({dt:g} s); lengthen it")
    return _gains_cached(float(dt), float(com_height), float(horizon), float(q_e), float(r), float(q_x), float(gravity))


def preview_gains_cache_info() -> functools._CacheInfo:
    """Hits and misses of the gain cache."""
    return _gains_cached.cache_info()


@functools.lru_cache(maxsize=64)
def _gains_cached(dt: float, com_height: float, horizon: float, q_e: float, r: float, q_x: float,
                  gravity: float) -> PreviewGains:
    """:func:`preview_gains` for validated arguments: the Riccati solution of (C3) and the gains (C5)."""
    model = cart_table(dt, com_height, gravity)
    A_t, b_t, I_t, F_t = augmented_system(model)
    Q_t = np.diag([q_e, q_x, q_x, q_x])
    P = scipy.linalg.solve_discrete_are(A_t, b_t[:, None], Q_t, np.array([[r]]))
    P = 0.5 * (P + P.T)
    G_I, G_x, G_p = gains_from_riccati(P, A_t, b_t, I_t, F_t, r, int(round(horizon / dt)))
    M, N = _closed_loop(model, G_I, G_x)
    for a in (P, G_x, G_p, M, N):
        a.setflags(write=False)
    return PreviewGains(model, q_e, q_x, r, horizon, P, G_I, G_x, G_p, M, N)


def augmented_system(model: CartTable) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The servo system of (C3): Ã (4,4), b̃ (4,), Ĩ (4,), F̃ (4,3) on the state (e, Δx)."""
    A, b, c = model.A, model.b, model.c
    A_t = np.zeros((4, 4))
    A_t[0, 0] = 1.0
    A_t[0, 1:] = c @ A
    A_t[1:, 1:] = A
    b_t = np.concatenate(([c @ b], b))
    I_t = np.array([1.0, 0.0, 0.0, 0.0])
    F_t = np.vstack((c @ A, A))
    return A_t, b_t, I_t, F_t


def gains_from_riccati(P: np.ndarray, A_t: np.ndarray, b_t: np.ndarray, I_t: np.ndarray, F_t: np.ndarray,
                       r: float, n_preview: int) -> tuple[float, np.ndarray, np.ndarray]:
    """G_I, G_x (3,) and G_p (n_preview,) from a Riccati solution P (C5)."""
    s = float(r + b_t @ P @ b_t)
    G_I = float(b_t @ P @ I_t) / s
    G_x = (b_t @ P @ F_t) / s
    A_c = A_t - np.outer(b_t, b_t @ P @ A_t) / s
    G_p = np.empty(n_preview)
    G_p[0] = -G_I
    X = -A_c.T @ P @ I_t
    for j in range(1, n_preview):
        G_p[j] = float(b_t @ X) / s
        X = A_c.T @ X
    return G_I, G_x, G_p


def _closed_loop(model: CartTable, G_I: float, G_x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closed loop on ζ(k) = (Σ_{i<k} e(i), x(k)) driven by w(k) = (p_ref(k), f(k)):
    ζ(k+1) = M ζ(k) + N w(k), with f(k) = −Σ_j G_p(j) p_ref(k+j) the preview feed-forward."""
    A, b, c = model.A, model.b, model.c
    K = G_I * c + G_x
    M = np.zeros((4, 4))
    M[0, 0] = 1.0
    M[0, 1:] = c
    M[1:, 0] = -b * G_I
    M[1:, 1:] = A - np.outer(b, K)
    N = np.zeros((4, 2))
    N[0, 0] = -1.0
    N[1:, 0] = b * G_I
    N[1:, 1] = b
    return M, N


def _convolve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The full linear convolution of ``a`` (…, N) and ``b`` (…, M) along the last axis, by FFT (numpy's pocketfft;
    real when both are real, complex otherwise).  ``scipy.signal`` would do the same, but importing it costs about
    a second."""
    n = a.shape[-1] + b.shape[-1] - 1
    size = 1 << (n - 1).bit_length()
    if np.iscomplexobj(a) or np.iscomplexobj(b):
        return np.fft.ifft(np.fft.fft(a, size) * np.fft.fft(b, size), size)[..., :n]
    return np.fft.irfft(np.fft.rfft(a, size) * np.fft.rfft(b, size), size)[..., :n]


def preview_feedforward(ref: np.ndarray, gains: PreviewGains) -> np.ndarray:
    """f(k) = −Σ_{j=1..N_L} G_p(j) p_ref(k+j) for every k, the reference held at its last value past the end.

    ``ref`` (N,) or (N,K) [m]; returns the same shape [m/s³].
    """
    ref = np.asarray(ref, dtype=float)
    n_l = gains.n_preview
    tail = np.repeat(ref[-1:], n_l, axis=0)
    padded = np.concatenate((ref[1:], tail), axis=0)  # p_ref(k+1) ... past the end
    # correlate each column with G_p: out[k] = Σ_j G_p[j] padded[k + j]
    kernel = gains.G_p[::-1]
    full = _convolve(np.moveaxis(padded, 0, -1), kernel)           # 'valid' part: the kernel wholly inside
    out = np.moveaxis(full[..., kernel.size - 1: padded.shape[0]], -1, 0)
    return -out[: ref.shape[0]]


def simulate(ref: np.ndarray, gains: PreviewGains, *, start: np.ndarray | float | None = None,
             exact_start: bool = True) -> PreviewResult:
    """Run the preview servo (C4) over a whole reference ZMP, from rest.

    ``ref`` (N,) or (N,K) reference ZMP [m], one column per horizontal axis;
    ``start`` the initial COG position [m] per column, at rest (default ``ref[0]``).

    Summing Katayama's incremental law Δu(i) from rest (x(−1) = x(0), u(−1) = 0)
    gives, exactly,

        u(k) = −G_I Σ_{i≤k} e(i) − G_x (x(k) − x(0)) − Σ_j G_p(j) (p_ref(k+j) − p_ref(j−1)),

    the LQ optimum of (C3) from rest (``exact_start=True``).  The printed
    law (C4) drops the constant terms, which vanish when the reference is constant
    over the first preview window; ``exact_start=False`` applies (C4) as printed,
    in coordinates centred on ``ref[0]``.  The reference is held at its last
    value past the end.

    The closed loop is linear and time invariant, so it is solved mode by mode
    (eigen-decomposition of the closed-loop matrix; each mode's first-order
    recursion is a convolution with its powers λ^m, by FFT), with the
    sample-by-sample form as a fall-back for an ill-conditioned eigenbasis.
    """
    rel, x0, offset, squeeze = _prepare(ref, start)
    f = preview_feedforward(rel, gains) + _start_constant(rel, x0, gains, exact_start)[None, :]
    state0 = np.vstack((np.zeros((1, rel.shape[1])), x0))
    zeta = _propagate(gains, rel, f, state0)
    return _outputs(gains, zeta, rel, f, offset, squeeze)


def simulate_loop(ref: np.ndarray, gains: PreviewGains, *, start: np.ndarray | float | None = None,
                  exact_start: bool = True) -> PreviewResult:
    """The law of :func:`simulate`, written sample by sample as in (C4) (slower; for checking)."""
    rel, x0, offset, squeeze = _prepare(ref, start)
    model = gains.model
    n, k = rel.shape
    kappa = _start_constant(rel, x0, gains, exact_start)
    padded = np.concatenate((rel, np.repeat(rel[-1:], gains.n_preview, axis=0)), axis=0)
    x = x0.copy()
    err_sum = np.zeros(k)
    xs = np.empty((n, 3, k))
    us = np.empty((n, k))
    for i in range(n):
        xs[i] = x
        err_sum = err_sum + model.c @ x - rel[i]
        u = -gains.G_I * err_sum - gains.G_x @ x - gains.G_p @ padded[i + 1: i + 1 + gains.n_preview] + kappa
        us[i] = u
        x = model.A @ x + np.outer(model.b, u)
    zmp = np.einsum("j,njk->nk", model.c, xs) + offset
    res = PreviewResult(xs[:, 0] + offset, xs[:, 1], xs[:, 2], zmp, us)
    return _squeeze(res) if squeeze else res


def _start_constant(rel: np.ndarray, x0: np.ndarray, gains: PreviewGains, exact: bool) -> np.ndarray:
    """κ = G_x x(0) + Σ_j G_p(j) p_ref(j−1) (exact start from rest), or 0 ((C4) as printed); (K,)."""
    if not exact:
        return np.zeros(rel.shape[1])
    n_l = gains.n_preview
    window = rel[:n_l]
    if window.shape[0] < n_l:
        window = np.concatenate((window, np.repeat(rel[-1:], n_l - window.shape[0], axis=0)), axis=0)
    return gains.G_x @ x0 + gains.G_p @ window


def _prepare(ref: np.ndarray, start: np.ndarray | float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """(reference − offset (N,K), initial state − offset (3,K), offset = ref[0] (K,), was 1-D)."""
    ref = np.asarray(ref, dtype=float)
    squeeze = ref.ndim == 1
    if squeeze:
        ref = ref[:, None]
    if ref.ndim != 2 or ref.shape[0] < 2:
        raise ParamError(f"reference ZMP of shape {ref.shape}: expected (N,) or (N,K) with N >= 2 samples")
    if not np.all(np.isfinite(ref)):
        raise ParamError("reference ZMP holds NaN or infinite values; check the footstep plan")
    k = ref.shape[1]
    offset = ref[0].copy()
    x0 = np.zeros((3, k))
    if start is not None:
        fits = np.ndim(start) <= 1 and np.size(start) in (1, k)
        pos = np.broadcast_to(np.asarray(start, dtype=float), (k,)) if fits else None
        if pos is None or not np.all(np.isfinite(pos)):
            raise ParamError(f"start position {np.asarray(start).tolist()!r}: expected {k} finite number(s) [m]")
        x0[0] = pos - offset
    return ref - offset, x0, offset, squeeze


def _propagate(gains: PreviewGains, ref: np.ndarray, f: np.ndarray, state0: np.ndarray) -> np.ndarray:
    """ζ(k) for k = 0..N−1 (shape (N,4,K)) from ζ(k+1) = M ζ(k) + N (p_ref(k), f(k))."""
    M, Nin = gains.closed_loop, gains.closed_loop_input
    n, k = ref.shape
    drive = Nin[:, 0, None, None] * ref.T[None] + Nin[:, 1, None, None] * f.T[None]  # (4,K,N)
    lam, V = np.linalg.eig(M)
    if np.linalg.cond(V) < _MODAL_COND_MAX:
        Vinv = np.linalg.inv(V)
        g = np.einsum("ij,jkn->ikn", Vinv, drive)  # modal drive (4,K,N)
        eta0 = Vinv @ state0  # (4,K)
        eta = np.empty((4, k, n), dtype=complex)
        steps = np.arange(n)
        for i in range(4):
            # η(m) = λ η(m−1) + g(m−1), from η(0): the forced part is Σ_{j<m} λ^(m−1−j) g(j), a convolution
            forced = np.zeros((k, n), dtype=complex)
            forced[:, 1:] = _convolve(g[i], lam[i] ** steps)[:, : n - 1]
            eta[i] = forced + eta0[i][:, None] * lam[i] ** steps[None, :]
        zeta = np.einsum("ij,jkn->nik", V, eta).real
        return zeta
    zeta = np.empty((n, 4, k))
    z = state0.copy()
    for m in range(n):
        zeta[m] = z
        z = M @ z + drive[:, :, m]
    return zeta


def _outputs(gains: PreviewGains, zeta: np.ndarray, ref: np.ndarray, f: np.ndarray, offset: np.ndarray,
             squeeze: bool) -> PreviewResult:
    """The trajectories of the states ζ (N,4,K) from :func:`_propagate`, with the jerk (C4) and the ZMP (C2)."""
    model = gains.model
    xs = zeta[:, 1:, :]
    err_prev = zeta[:, 0, :]
    K = gains.G_I * model.c + gains.G_x
    u = -gains.G_I * err_prev - np.einsum("j,njk->nk", K, xs) + gains.G_I * ref + f
    zmp = np.einsum("j,njk->nk", model.c, xs) + offset
    res = PreviewResult(xs[:, 0] + offset, xs[:, 1].copy(), xs[:, 2].copy(), zmp, u)
    return _squeeze(res) if squeeze else res


def _squeeze(res: PreviewResult) -> PreviewResult:
    """The single column of a result for a 1-D reference."""
    return PreviewResult(*(a[:, 0] for a in (res.x, res.dx, res.ddx, res.zmp, res.jerk)))


def _check_positive(**values: float) -> None:
    """Raise :class:`ParamError` naming the first value that is not a positive finite number."""
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) or not math.isfinite(value) \
                or value <= 0:
            raise ParamError(f"{name}={value!r}: expected a positive finite number")
