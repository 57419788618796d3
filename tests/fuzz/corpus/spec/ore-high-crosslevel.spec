# ORE B176 "high" disturbance: cross-level, published as an angle spectrum
#   S_c(Omega) = (A_v/b_r^2) Omega_c^2 Omega^2 / ((Omega^2+Omega_r^2)(Omega^2+Omega_c^2)(Omega^2+Omega_s^2))
#   [rad^2/(rad/m)]; loaded as the height difference dz = 2 b_r angle, PSD x 4 b_r^2.
name     = ore-high-crosslevel
quantity = crosslevel
formula  = ore-crosslevel
variable = rad/m
sided    = one
unit     = m
A_v      = 1.080e-6 m^2 rad/m
b_r      = 0.75 m
Omega_c  = 0.8246 rad/m
Omega_r  = 0.0206 rad/m
Omega_s  = 0.438 rad/m
band     = 0.5:80
source   = ORE B176 / ERRI German high-speed spectra, "high" disturbance level; one-sided per rad/m reading confirmed by the GENSYS manual's tabulated "ORE B176 high level" spectrum in m^2/(1/m)
note     = b_r = 0.75 m is the source railway's half distance between rails; the angle PSD is converted to dz = 2 b_r angle (x 4 b_r^2)
note     = band 0.5-80 m as used by public codes (3-150 m is also in use)
