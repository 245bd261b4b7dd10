defaults:
  - her
  - _self_
her: false
