# ISO 8608 road class A (geometric-centre value): G_d(n) = G_d(n0) (n/n0)^(-w)
name     = iso8608-a
quantity = vertical
formula  = iso8608
variable = cycle/m
sided    = one
unit     = m
G0       = 16e-6 m^3
n0       = 0.1 cycle/m
w        = 2
band     = 0.25:100
source   = ISO 8608 road profile class A, geometric-centre value G_d(n0) = 16e-6 m^3 (class range G_d(n0) < 32e-6 m^3)
note     = a road-surface class, for rubber-tyred running gear; band 0.01-4 cycle/m as used in public codes
