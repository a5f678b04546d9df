# smoke: seconds; what the tests and a first look use. No learning is expected at this scale.
profile: smoke
threads: 0                 # 0: all cores
collect:
  sequences: 4
  length: 20
