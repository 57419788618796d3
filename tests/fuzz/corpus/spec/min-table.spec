name=t
quantity=gauge
formula=table
variable=cycle/m
sided=two
unit=mm
source=s
table:
0.01, 100
0.1 10
1	1
