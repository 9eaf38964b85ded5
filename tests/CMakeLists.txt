find_package(GTest REQUIRED)
include(GoogleTest)

# Fast unit tests of the DOLFINx-free core.
add_executable(test_core test_mesh.cpp test_stokeslet.cpp test_stokeslet_p2.cpp test_double_layer.cpp test_treecode.cpp test_single_layer_operator.cpp test_plane_wall.cpp test_two_surfaces.cpp test_geometry.cpp test_scene.cpp test_time.cpp
                         test_wrinkles.cpp test_motion.cpp)
target_link_libraries(test_core PRIVATE capsule_core GTest::gtest GTest::gtest_main)
gtest_discover_tests(test_core DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTIES LABELS "unit")

# Membrane laws assembled by DOLFINx.
add_executable(test_laws test_laws.cpp test_law_analysis.cpp test_bending.cpp petsc_test_main.cpp)
target_link_libraries(test_laws PRIVATE capsule_wall GTest::gtest)
gtest_discover_tests(test_laws DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTIES LABELS "unit")

# Shell wall of the capsule.
add_executable(test_shell test_shell.cpp petsc_test_main.cpp)
target_link_libraries(test_shell PRIVATE capsule_wall GTest::gtest)
gtest_discover_tests(test_shell DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTIES LABELS "unit")

# capsule plan's error and cost model (driver, pure given its pilots).
add_executable(test_plan test_plan.cpp test_contrast.cpp test_run_checks.cpp test_contact.cpp petsc_test_main.cpp)
target_link_libraries(test_plan PRIVATE capsule_driver GTest::gtest)
gtest_discover_tests(test_plan DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120 WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} PROPERTIES LABELS "unit")

# End-to-end checks of the capsule binary (tests/cli_checks.py).
foreach(check bad_input laws_listed unstable_run gmsh_scene volume_conservation small_deformation
              shell_benchmarks shell_locking shell_capsule_short time_convergence
              mpi_two_ranks rkc_order rkc_beyond_eq19 rkc_stages_grow rkc_absurd_tolerance
              default_dt_stiff_walls flows bad_input_edges output_directory
              volume_drift static_bad_input signals resume characterize
              wrinkle_study_jobs steady_and_warnings p2_membrane auto_wall_and_goal plan
              lock_race resume_refusals hostile_environment mpi_resume_refusal second_signal
              steady_t_max wrinkles_input octahedron_roughness build_discovery planned_resume
              viscosity_contrast motion render keys_reference prestress far_field
              reshaped_start_guards default_tolerance
              shell_mpi bending rkc_strong_load contrast_reshaped_start
              start_guards earlier_results_kept outputs_and_children drop_volume ros2
              law_files law_file_errors law_command small_deformation_moduli
              law_stability_warning plane_wall capsule_pair)
  add_test(NAME cli.${check}
           COMMAND ${PYTHON_FORMS} ${CMAKE_SOURCE_DIR}/tests/cli_checks.py $<TARGET_FILE:capsule> ${check}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.${check} PROPERTIES LABELS "short" TIMEOUT 600)
endforeach()

# A full disk (a tmpfs mounted by the check; skipped, exit 77, where mount is not allowed).
add_test(NAME cli.full_disk
         COMMAND ${PYTHON_FORMS} ${CMAKE_SOURCE_DIR}/tests/cli_checks.py $<TARGET_FILE:capsule> full_disk
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(cli.full_disk PROPERTIES LABELS "short" TIMEOUT 600 SKIP_RETURN_CODE 77)

# Long validations (make validate): ctest label "validation".
foreach(check small_deformation_fine mesh_convergence shell_membrane_limit dl_saddle_warning jeffery_orbit)
  add_test(NAME validation.${check}
           COMMAND ${PYTHON_FORMS} ${CMAKE_SOURCE_DIR}/tests/cli_checks.py $<TARGET_FILE:capsule> ${check}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(validation.${check} PROPERTIES LABELS "validation" TIMEOUT 3600)
endforeach()

# Fuzzing (issue 9): libFuzzer targets of the scene reader, the .msh reader, the
# surface-mesh checks and the analysis commands' arguments, built with clang + ASan/UBSan
# by tests/fuzz/run_fuzz.sh from the seed corpus in tests/fuzz/. The suite tries a fixed
# number of inputs from a fixed seed (5-25 s each here), so a pass or a finding is the
# same on every machine; it used to run 20 s from a random seed, and a fresh-clone CI run
# found a toml++ path that earlier runs had missed (issue 36). Exploration is separate:
# CAPSULE_FUZZ_SECONDS=600 bash tests/fuzz/run_fuzz.sh scene 0 build (a random seed, a
# working corpus that grows over runs). make test runs them (ctest label "fuzz").
foreach(target_runs scene:40000 mesh:300 mesh_check:200000 cli:12000)
  string(REPLACE ":" ";" target_runs ${target_runs})
  list(GET target_runs 0 target)
  list(GET target_runs 1 runs)
  add_test(NAME fuzz.${target}
           COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz.sh ${target} ${runs} ${CMAKE_BINARY_DIR}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(fuzz.${target} PROPERTIES LABELS "fuzz" TIMEOUT 900)
endforeach()
# Law files (issue 40): mutated law files through `capsule law` (a fixed seed; each is a
# Python run and a compile, so 12 mutants, not a libFuzzer loop).
add_test(NAME fuzz.law_files
         COMMAND ${PYTHON_FORMS} ${CMAKE_SOURCE_DIR}/tests/cli_checks.py $<TARGET_FILE:capsule> law_fuzz
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(fuzz.law_files PROPERTIES LABELS "fuzz" TIMEOUT 900)

# The documentation (issue 24): the MkDocs site builds with --strict and every internal
# link and anchor resolves (the checker's self-test plants defects first); every command
# shown in README.md and docs/*.md exists and takes its options, the marked ones run.
add_test(NAME docs.site_checker
         COMMAND ${PYTHON_FORMS} ${CMAKE_SOURCE_DIR}/scripts/build_docs.py --self-test
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
add_test(NAME docs.site
         COMMAND ${PYTHON_FORMS} ${CMAKE_SOURCE_DIR}/scripts/build_docs.py --build-dir ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.site_checker docs.site PROPERTIES LABELS "unit" TIMEOUT 300)
add_test(NAME docs.commands
         COMMAND ${PYTHON_FORMS} ${CMAKE_SOURCE_DIR}/tests/docs_commands.py ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(docs.commands PROPERTIES LABELS "short" TIMEOUT 900)
