targets:
  - mesh: @DATA@/targets/board/board.obj
---
targets: []
