target: {mesh: @DATA@/targets/board/board.obj, bounding_box: {centre: [1.5, 0, 1.5], size: [0.2, 1, 1]}}
curve: {origin: [0.8, 0, 1.5]}
force: {start_N: 5, start_N: -5}
