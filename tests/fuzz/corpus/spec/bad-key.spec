name=x
foo bar
