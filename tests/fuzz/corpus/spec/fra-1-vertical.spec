# US FRA track class 1: vertical profile, Garg & Dukkipati form
#   S_v(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))   [cm^2/(rad/m)]
name     = fra-1-vertical
quantity = vertical
formula  = fra-vertical
variable = rad/m
sided    = one
unit     = cm
k        = 0.25
A_v      = 1.2107 cm^2 rad/m
Omega_c  = 0.8245 rad/m
band     = 1.524:304.8
source   = US FRA track class 1, vertical profile, Garg & Dukkipati form
note     = sidedness not confirmed (implementations differ by 2x in variance): ASSUMED one-sided; if the source means two-sided, this file gives half the variance
note     = diverges as 1/Omega^2 at long wavelengths: integrate over a band (1.524-304.8 m, 5-1000 ft, as used in public codes)
note     = not the Fryba (1996) "FRA" form G(n) = A Omega2^2 (n^2 + Omega1^2)/(n^4 (n^2 + Omega2^2)); the two are not interchangeable
