"""Energy models shared by the tests: every kind the toolkit builds."""

from rodbvp.energy.models import (
    anisotropic_cubic,
    anisotropic_kirchhoff,
    anisotropic_quartic,
    bend_twist_coupling,
    isotropic_cubic,
    isotropic_kirchhoff,
    isotropic_quartic,
)

MODELS = {
    "isotropic": isotropic_kirchhoff(chi3=0.7),
    "isotropic_c0": isotropic_kirchhoff(chi3=0.9, c0=0.6, c3=-0.3),
    "anisotropic": anisotropic_kirchhoff(chi2=1.4, chi3=0.8, c1=0.2, c2=-0.1, c3=0.3),
    "coupled": anisotropic_kirchhoff(chi2=1.2, chi3=0.9) + bend_twist_coupling(0.2, -0.15),
    "anharmonic": anisotropic_kirchhoff(chi2=1.1, chi3=0.7)
    + anisotropic_cubic(0.1, -0.2, 0.05, 0.1, 0.03)
    + anisotropic_quartic(0.05, 0.02, 0.1, 0.07, 0.01),
    "isotropic_anharmonic": isotropic_kirchhoff(0.8) + isotropic_cubic(0.1, 0.05)
    + isotropic_quartic(0.02, 0.03, 0.01),
    "anisotropic_plain": anisotropic_kirchhoff(chi2=1.3, chi3=0.8) + anisotropic_quartic(0.05, 0.02),
}
#: Planar motion is an equilibrium only for energies with S_1 = S_3 = 0 at kappa_1 = kappa_3 = 0.
PLANAR_MODELS = {"isotropic", "anisotropic_plain"}
