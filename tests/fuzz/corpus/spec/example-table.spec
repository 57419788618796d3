# Example of a tabulated spectrum (formula = table), written by tests/oracle/gen_spectra.py.
# Rows sampled from ore-high-vertical: S_v(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2)(Omega^2 + Omega_c^2))
# with A_v = 1.080e-6 m^2 rad/m, Omega_c = 0.8246 rad/m, Omega_r = 0.0206 rad/m, one-sided per rad/m.
# Between rows the table interpolates log-log; outside Omega 0.05-15 rad/m it is undefined.
name     = example-table
quantity = vertical
formula  = table
variable = rad/m
sided    = one
unit     = m
band     = 0.5:80
source   = example generated from ore-high-vertical (ORE B176 high, vertical) at 9 wavenumbers by tests/oracle/gen_spectra.py; not a measurement
note     = an example of the table format; log-log interpolation between these few rows departs from the ORE formula by up to 6 % inside the band (5.6 % at worst)
table:
# Omega [rad/m]  S [m^2/(rad/m)]
0.05    0.00036795871715076861
0.1     0.00010210190704519872
0.2     2.5232238593911458e-05
0.5     3.1533136104519577e-06
1.0     4.3694410363390755e-07
2.0     3.9224889900692441e-08
5.0     1.1438487600361333e-09
10.0    7.2939959336102254e-11
15.0    1.4462190340928136e-11
