# The 3D laminate example (examples/laminate_3d_ball.yaml) at a small size, end to end as ./run.sh
# runs it: a 24 mm pane supported on a 20 mm square, 0.8 mm at the impact, to 6 of its 100 us.
# The outer ply must crack under the ball (on demand, facet joints), with the ledger within 1 %,
# and its 3D report must carry the cracks, pieces, the cone's 22-degree reference and pictures.
# The full example is its own run (docs/performance.md).
add_test(NAME example_laminate_3d_ball_fractures
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_example.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples/laminate_3d_ball.yaml
                 ${OUT}/ball3d 1e-2 "s/span: 60 mm/span: 24 mm/" "s/width: 60 mm/width: 24 mm/"
                 "s/positions: \\[25 mm, 25 mm\\]/positions: [10 mm, 10 mm]/"
                 "s/element_size: 4 mm/element_size: 2 mm/"
                 "s/element_size: 0.5 mm, transition: 15 mm/element_size: 0.8 mm, transition: 5 mm/"
                 "s/end_time: 100 us/end_time: 6 us/" "s/output_interval: 10 us/output_interval: 2 us/")
set_tests_properties(example_laminate_3d_ball_fractures PROPERTIES COST 500 TIMEOUT 600)
add_test(NAME example_laminate_3d_ball_cracks
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_cracks.sh ${OUT}/ball3d/results outer)
set_tests_properties(example_laminate_3d_ball_cracks PROPERTIES DEPENDS example_laminate_3d_ball_fractures)
add_test(NAME example_laminate_3d_ball_post
         COMMAND sh -c "\"$0\" post \"$1/results\" --out \"$1/report\" && \"$2\" \"$1/report\""
                 ${FDEM} ${OUT}/ball3d ${CMAKE_CURRENT_SOURCE_DIR}/check_report3d.sh)
set_tests_properties(example_laminate_3d_ball_post PROPERTIES DEPENDS example_laminate_3d_ball_fractures
                     ENVIRONMENT "POST_CRACKED_PLIES=outer")
add_example_mesh_and_check(laminate_3d_ball)  # its full-size mesh and `fdem check` (CMakeLists.txt)
# The circular pane (examples/circular_pane_3d.yaml) at a small size: a 24 mm disc on a ring of
# radius 10 mm, 0.8 mm at the impact, the ball 10 um above the pane, to 10 of its 40 us (6 s).
# The ledger within 1 % (solve_example.sh), then the ring's nodes never moved vertically and the
# back face under the impact moved down (check_circular_pane.sh), and `fdem post`'s 3D report has
# a contact force, the back face's deflection and the mass conserved (check_circular_report.sh).
add_test(NAME example_circular_pane_3d_solve
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solve_example.sh ${FDEM} ${CMAKE_SOURCE_DIR}/examples/circular_pane_3d.yaml
                 ${OUT}/circular3d 1e-2 "s/diameter: 60 mm/diameter: 24 mm/"
                 "s/positions: \\[27 mm\\]/positions: [10 mm]/" "s/gap: 0.05 mm/gap: 0.01 mm/"
                 "s/element_size: 3 mm/element_size: 2 mm/"
                 "s/element_size: 0.5 mm, transition: 12 mm/element_size: 0.8 mm, transition: 5 mm/"
                 "s/end_time: 40 us/end_time: 10 us/" "s/output_interval: 4 us/output_interval: 2 us/")
set_tests_properties(example_circular_pane_3d_solve PROPERTIES COST 30 TIMEOUT 300)
add_test(NAME example_circular_pane_3d_held
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_circular_pane.sh ${OUT}/circular3d/results 0.010 1e-7)
set_tests_properties(example_circular_pane_3d_held PROPERTIES DEPENDS example_circular_pane_3d_solve)
add_test(NAME example_circular_pane_3d_post
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_circular_report.sh ${FDEM} ${OUT}/circular3d)
set_tests_properties(example_circular_pane_3d_post PROPERTIES DEPENDS example_circular_pane_3d_solve)
add_example_mesh_and_check(circular_pane_3d)  # its full-size mesh and `fdem check` (CMakeLists.txt)
