name=t
quantity=vertical
formula=table
variable=rad/m
sided=one
unit=m
source=s
table:
1 1e308
2 1e307
