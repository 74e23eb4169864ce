# expect: (yaml)
name: [unclosed
