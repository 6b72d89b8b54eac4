a.b.c=&x [1, *x]
anchors: &a {b: &b [1, 2], c: *b}
alias: *a
list: [[1, 2], {k: v}, ~, .nan, -.inf, 0x1f, 1e400]
? [complex, key]
: value
multiline: |
  two
  lines
