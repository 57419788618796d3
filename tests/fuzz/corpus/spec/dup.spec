name=x
name=y
