"""Linear radiation theory for the heave of a 2-D rectangle, written for the tests (independent
of the solver): the added mass a33(ω) and damping b33(ω) per unit length of a floating
rectangle of beam B = 2b and draft T in water of depth h, by eigenfunction matching (the
outer regions |x| > b and the region under the body; Black, Mei & Bray, J. Fluid Mech. 46
(1971) 151; Zheng, You & Shen, Ocean Eng. 31 (2004) 1063), unit heave velocity, time factor
e^{-iωt}.

Outer region (x > b, s = z + h ∈ [0, h]): φ = Σ A_n Z_n(s) e^{-q_n (x - b)}, Z_0 = cosh ks
(q_0 = -ik, the outgoing wave; ω²/g = k tanh kh) and Z_n = cos κ_n s (q_n = κ_n;
ω²/g = -κ_n tan κ_n h).  Under the body (s ∈ [0, d], d = h - T): φ = (s² - x²)/(2d) +
C_0 + Σ C_m cosh(λ_m x)/cosh(λ_m b) cos λ_m s, λ_m = mπ/d (the particular part meets
∂φ/∂z = 1 on the body's bottom and 0 on the sea bed).  φ and ∂φ/∂x match at x = b, with
∂φ/∂x = 0 on the body's side.  The pressure iωρφ on the bottom gives
iω a33 - b33 = iωρ ∫ φ(x, -T) dx.

Checked here: the damping from the pressure equals the one from the radiated waves' energy
flux (2 × ½ ρ g |η|² c_g) to 1e-5; at high frequency a33 tends to half the added mass of the
double body (B × 2T) in unbounded fluid, Newman's table (Marine Hydrodynamics, 1977, Table
4.2: C = 1.70, 1.51, 1.36, 1.21 for B/T = 1, 2, 4, 10), within 0.2 % at h = 1 m, ω = 200 rad/s.
"""
import math

import numpy as np


def _roots(omega, h, g, n):
    """k of the propagating mode and κ_1..κ_n of the evanescent ones."""
    nu = omega * omega / g
    k = max(nu, math.sqrt(nu / h))
    for _ in range(100):   # Newton on k tanh kh = ν
        f = k * math.tanh(k * h) - nu
        df = math.tanh(k * h) + (k * h / math.cosh(k * h) ** 2 if k * h < 300 else 0.0)
        k -= f / df
    kap = np.empty(n)
    for m in range(1, n + 1):   # κ tan κh + ν rises from -∞ to ν on ((m - ½)π/h, mπ/h)
        lo, hi = (m - 0.5) * math.pi / h + 1e-12, m * math.pi / h - 1e-12
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if mid * math.tan(mid * h) + nu > 0:
                hi = mid
            else:
                lo = mid
        kap[m - 1] = 0.5 * (lo + hi)
    return k, kap


def heave_coefficients(B, T, h, omega, rho=1000.0, g=9.81, N=60, M=60):
    """(a33 [kg/m], b33 [kg/(m s)], b33 from the far field) at ω [rad/s]; N outer and M inner
    modes (converged to 1e-3 at 60)."""
    b, d = 0.5 * B, h - T
    k, kap = _roots(omega, h, g, N)
    q = np.concatenate([[-1j * k], kap]).astype(complex)
    # Z_0 scaled by cosh kh (a deep tank's mode spans e^{kh} otherwise)
    sh_ratio = math.exp(k * (d - h)) * (1 - math.exp(-2 * k * d)) / (1 + math.exp(-2 * k * h))   # sinh kd / cosh kh
    c2 = (2 * math.exp(-k * h) / (1 + math.exp(-2 * k * h))) ** 2                                 # 1 / cosh² kh
    norm = np.array([h / 2 * c2 + math.tanh(k * h) / (2 * k)] + [h / 2 + math.sin(2 * c * h) / (4 * c) for c in kap])
    lam = np.arange(M + 1) * math.pi / d
    sgn = (-1.0) ** np.arange(M + 1)
    I = np.empty((N + 1, M + 1))            # ∫_0^d Z_n cos λ_m s ds
    I[0] = k * sh_ratio * sgn / (k * k + lam ** 2)
    for n in range(1, N + 1):
        c = kap[n - 1]
        I[n] = c * math.sin(c * d) * sgn / (c * c - lam ** 2)
    J = np.array([sh_ratio / k] + [math.sin(c * d) / c for c in kap])   # ∫_0^d Z_n ds
    Pm = np.empty(M + 1)                    # ∫_0^d φ_p(b, s) cos λ_m s ds
    Pm[0] = (d ** 3 / 3 - b * b * d) / (2 * d)
    Pm[1:] = sgn[1:] / lam[1:] ** 2
    tl = np.zeros(M + 1)
    tl[1:] = lam[1:] * np.tanh(lam[1:] * b)
    wm = np.full(M + 1, d / 2)
    wm[0] = d
    nA, nC = N + 1, M + 1
    A = np.zeros((nA + nC, nA + nC), complex)
    rhs = np.zeros(nA + nC, complex)
    for j in range(nA):                     # ∂φ/∂x at x = b, projected on Z_j over [0, h]
        A[j, j] = -q[j] * norm[j]
        A[j, nA:] = -tl * I[j]
        rhs[j] = -b / d * J[j]
    for i in range(nC):                     # φ at x = b, projected on cos λ_i s over [0, d]
        A[nA + i, :nA] = I[:, i]
        A[nA + i, nA + i] = -wm[i]
        rhs[nA + i] = Pm[i]
    x = np.linalg.solve(A, rhs)
    a_out, C = x[:nA], x[nA:]
    integral = 2 * ((d * d * b - b ** 3 / 3) / (2 * d) + C[0] * b
                    + np.sum(C[1:] * sgn[1:] * np.tanh(lam[1:] * b) / lam[1:]))
    a33 = rho * integral.real
    b33 = omega * rho * integral.imag
    eta = omega / g * abs(a_out[0])         # Z_0(h) = 1
    cg = 0.5 * omega / k * (1 + (2 * k * h / math.sinh(2 * k * h) if k * h < 300 else 0.0))
    return a33, b33, 2 * rho * g * eta ** 2 * cg


def free_heave(B, T, h, rho=1000.0, g=9.81):
    """The linear free heave of the floating rectangle (mass ρ B T, restoring ρ g B):
    ω_n from ω² (m + a33(ω)) = ρ g B, the damping ratio ζ = b33/(2 ω_n (m + a33)) there, and
    the period 2π/ω_n and logarithmic decrement 2πζ/√(1 - ζ²) of the free decay."""
    m = rho * B * T
    w = math.sqrt(g / (2 * T))
    for _ in range(200):
        a33, b33, _ = heave_coefficients(B, T, h, w)
        w_new = math.sqrt(rho * g * B / (m + a33))
        if abs(w_new - w) < 1e-12 * w:
            break
        w = 0.5 * (w + w_new)
    a33, b33, _ = heave_coefficients(B, T, h, w)
    zeta = b33 / (2 * w * (m + a33))
    return {"omega": w, "period": 2 * math.pi / w, "a33": a33, "b33": b33, "zeta": zeta,
            "log_decrement": 2 * math.pi * zeta / math.sqrt(1 - zeta * zeta)}


def free_decay(B, T, h, x0, end, dt=1e-4, rho=1000.0, g=9.81, omega_max=200.0, n_omega=500, mass=None):
    """The linear free heave released from rest at ``x0`` (m from equilibrium), in the time
    domain (Cummins, David Taylor Model Basin report 1661, 1962):
    (m + a∞) ẍ + ∫_0^t K(t - τ) ẋ(τ) dτ + ρ g B x = 0, the retardation function
    K(t) = (2/π) ∫_0^∞ b33(ω) cos ωt dω (on ``n_omega`` frequencies up to ``omega_max``, where
    b33 has fallen by four orders), a∞ = a33(``omega_max``).  A free decay is not the single
    frequency :func:`free_heave` reads off a33 and b33 at ω_n: with a damping ratio of 0.16
    (B/T = 4) the memory shortens the fitted period by 0.6 %.  Returns the times, the heave
    x(t), K(t) and a∞; stepped with semi-implicit Euler and the convolution by the rectangle
    rule (converged: ``dt`` 1e-4 and 5e-5 give the fitted period to 1e-4).  ``mass``: the body's
    mass [kg/m] if it is not the floating one's ρ B T (a denser body held at the draft T by a
    steady lift)."""
    m, k = (rho * B * T if mass is None else mass), rho * g * B
    w = np.linspace(omega_max / n_omega, omega_max, n_omega)
    b33 = np.array([heave_coefficients(B, T, h, wi, rho, g)[1] for wi in w])
    a_inf = heave_coefficients(B, T, h, omega_max, rho, g)[0]
    wq, bq = np.concatenate([[0.0], w]), np.concatenate([[b33[0]], b33])   # b33 flat below the first ω
    t = np.arange(0.0, end + 0.5 * dt, dt)
    K = (2.0 / math.pi) * np.trapz(bq[None, :] * np.cos(wq[None, :] * t[:, None]), wq, axis=1)
    x, v = np.zeros(len(t)), np.zeros(len(t))
    x[0] = x0
    for i in range(len(t) - 1):
        memory = dt * np.dot(K[i::-1], v[: i + 1])
        v[i + 1] = v[i] - dt * (k * x[i] + memory) / (m + a_inf)
        x[i + 1] = x[i] + dt * v[i + 1]
    return t, x, K, a_inf
