# SNCF spectrum, good track: G(n) = A / (1 + n/n0)^3
name     = sncf-good
quantity = vertical
formula  = sncf
variable = cycle/m
sided    = one
unit     = m
A        = 0.509 * 308e-6 m^2/(cycle/m)
n0       = 0.0489 1/m
band     = 2:40
source   = SNCF spectrum (good track), A = 0.509*308e-6, n0 = 0.0489 1/m
note     = units not confirmed: the reference gives no unit for A and "1/m" for n0; ASSUMED n in cycles/m and G one-sided in m^2/(cycle/m)
note     = sidedness not stated in the reference: ASSUMED one-sided
note     = the original SNCF publication is not identified in the reference notes
