# The slanted-edge MTF and PSF (synthetic edges with analytic MTF50s, the shared real edges, bad
# input), Richardson-Lucy deconvolution (plain and RL-TV, the PSF files), and `microdome calibrate mtf` and
# `microdome hdr --deconvolve` end to end.
microdome_add_test(NAME test_calibration SOURCES test_slanted_edge.cpp test_deconvolution.cpp test_deconvolution_sim.cpp
  LIBS microdome_core_calibration microdome_core_sim)
microdome_add_test(NAME test_calibration_cli SOURCES test_calibrate_mtf_cli.cpp test_hdr_deconvolve_cli.cpp
  LIBS microdome_core_calibration LABELS cli)
add_dependencies(test_calibration_cli microdome)
# Colour from a ColorChecker: the simulated perturbed and nominal rigs against their truth, charts
# rendered in the test (and from the BabelColor spectra in ../shared), bad input, `calibrate color`.
microdome_add_test(NAME test_colour_calibration SOURCES test_colour_calibration.cpp
  LIBS microdome_core_calibration microdome_core_sim LABELS cli)
add_dependencies(test_colour_calibration microdome)
# The calibration folder (sections, the rig check, applying it to rigs and sessions) and the parts'
# plans; the resolution part on a perturbed simulated rig against its PSF.
microdome_add_test(NAME test_calibration_file SOURCES test_calibration_file.cpp
  LIBS microdome_core_calibration microdome_core_sim microdome_core_session microdome_core_capture)
# A rig file's calibration reaching every capture, `calibrate apply` and `show`, another rig refused.
microdome_add_test(NAME test_calibration_capture_cli SOURCES test_calibration_capture_cli.cpp
  LIBS microdome_core_calibration microdome_core_capture microdome_core_session LABELS cli)
add_dependencies(test_calibration_capture_cli microdome)
# The stage normal, per-LED intensities and flat field from a white target (simulated perturbed rig
# against its truth; the chrome-ball reference refused when it scatters; an analytic target; the flat
# field through calibratedImageSource; bad input; `microdome calibrate stage|intensity`).
microdome_add_test(NAME test_white_target SOURCES test_white_target.cpp
  LIBS microdome_core_calibration microdome_core_sim LABELS cli)
add_dependencies(test_white_target microdome)
# Light positions from a chrome ball (analytic balls and highlights of our own, bad input, the
# simulated perturbed rig against its truth with the nominal rig's error beside it, two placements,
# `microdome calibrate lights`) and the dome's stray light from the ball's shadow (`calibrate stray`).
microdome_add_test(NAME test_light_calibration SOURCES test_light_calibration.cpp
  LIBS microdome_core_calibration microdome_core_sim LABELS cli)
add_dependencies(test_light_calibration microdome)
microdome_add_test(NAME test_stray_calibration SOURCES test_stray_calibration.cpp
  LIBS microdome_core_calibration microdome_core_sim LABELS cli)
add_dependencies(test_stray_calibration microdome)
