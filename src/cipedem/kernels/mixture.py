"""Mixture properties of the three phases on the grid (docs/method.md §1).

At a node with solid fraction s and liquid fraction c of its fluid part:

    φ_l = (1 - s) c,   φ_g = 1 - s - φ_l,
    ρ = φ_l ρ_l + φ_g ρ_g + s ρ_s,   μ = φ_l μ_l + φ_g μ_g + s μ_s,
    1/K = φ_l / K_l + φ_g / K_g + s / K_s        (Wood's mixture compressibility; K = ρ C²
                                                  enters the C-CUP pressure equation (6)).

The solid's density ρ_s and bulk modulus K_s are per node: a scene holds solids of several
densities, and the coupling's solid density is the particles' mass over their area.
"""
import numba as nb


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def mixture_at(j, i, s, c, rho_l, rho_g, rho_s, mu_l, mu_g, mu_s, K_l, K_g, K_s, phi_l, rho, mu, kinv):
    """Node (j, i): φ_l, ρ, μ, 1/K from the solid fraction s and the liquid fraction c."""
    l = (1.0 - s) * c
    g = 1.0 - s - l
    phi_l[j, i] = l
    rho[j, i] = l * rho_l + g * rho_g + s * rho_s
    mu[j, i] = l * mu_l + g * mu_g + s * mu_s
    kinv[j, i] = l / K_l + g / K_g + s / K_s


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def fraction_properties(C, phi_s, rho_l, rho_g, rho_s, mu_l, mu_g, mu_s, K_l, K_g, K_s,
                        phi_l, rho, mu, kinv):
    """Mixture on every node (ghosts included) with the liquid given by the fraction C of the
    fluid part; ``rho_s`` and ``K_s`` are arrays."""
    ny, nx = C.shape
    for j in range(ny):
        for i in range(nx):
            mixture_at(j, i, phi_s[j, i], C[j, i], rho_l, rho_g, rho_s[j, i],
                       mu_l, mu_g, mu_s, K_l, K_g, K_s[j, i], phi_l, rho, mu, kinv)
