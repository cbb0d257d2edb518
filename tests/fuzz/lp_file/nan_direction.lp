2
a.png nan 0 1
b.png 0 0 1
