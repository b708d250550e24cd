targets:
  - mesh: @DATA@/targets/board/board.obj
    pose: {position: [1.5, 0, 0.35], position: [0, 0, 0]}
