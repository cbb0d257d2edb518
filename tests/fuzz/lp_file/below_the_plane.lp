1
a.png 0 0 -1
