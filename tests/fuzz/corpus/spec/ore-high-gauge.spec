# ORE B176 "high" disturbance: gauge variation.
#   S_g(Omega) = A_g Omega_c^2 Omega^2 / ((Omega^2+Omega_r^2)(Omega^2+Omega_c^2)(Omega^2+Omega_s^2))  [m^2/(rad/m)]
name     = ore-high-gauge
quantity = gauge
formula  = ore-gauge
variable = rad/m
sided    = one
unit     = m
A_g      = 1.032e-7 m^2 rad/m
Omega_c  = 0.8246 rad/m
Omega_r  = 0.0206 rad/m
Omega_s  = 0.438 rad/m
band     = 0.5:80
source   = ORE B176 / ERRI German high-speed spectra, "high" disturbance level; one-sided per rad/m reading confirmed by the GENSYS manual's tabulated "ORE B176 high level" spectrum in m^2/(1/m)
note     = A_g confirmed by one source only
note     = band 0.5-80 m as used by public codes (3-150 m is also in use)
