# ORE B176 "high" disturbance: lateral alignment of one rail.
#   S_a(Omega) = A_a Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))   [m^2/(rad/m)]
name     = ore-high-alignment
quantity = alignment
formula  = ore-alignment
variable = rad/m
sided    = one
unit     = m
A_a      = 6.125e-7 m^2 rad/m
Omega_c  = 0.8246 rad/m
Omega_r  = 0.0206 rad/m
band     = 0.5:80
source   = ORE B176 / ERRI German high-speed spectra, "high" disturbance level; one-sided per rad/m reading confirmed by the GENSYS manual's tabulated "ORE B176 high level" spectrum in m^2/(1/m)
note     = band 0.5-80 m as used by public codes (3-150 m is also in use)
note     = GENSYS holds its tabulated PSD flat below n = 0.00318 cycle/m; this file applies the formula down to n = 0
