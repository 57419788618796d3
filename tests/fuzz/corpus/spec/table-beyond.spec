name=t
quantity=vertical
formula=table
variable=rad/m
sided=one
unit=m
band=0.1:10
source=s
table:
1 1e-4
2 1e-5
