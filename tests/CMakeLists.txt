find_package(GTest 1.12 REQUIRED CONFIG)
include(GoogleTest)

add_library(sketchbone_test_support INTERFACE)
target_include_directories(sketchbone_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# The Khronos glTF validator (npm's gltf-validator, which ./run.sh test installs into
# .tools/) checks every glTF a test writes (support/gltf_check.h), where node is found.
find_program(SKETCHBONE_NODE NAMES node nodejs)
target_compile_definitions(sketchbone_test_support INTERFACE
  SKETCHBONE_SHARED_DATA_DEFAULT="${SKETCHBONE_SHARED_DATA}"
  SKETCHBONE_NODE="${SKETCHBONE_NODE}"
  SKETCHBONE_GLTF_VALIDATE="${CMAKE_CURRENT_SOURCE_DIR}/gltf/validate.js"
  SKETCHBONE_NODE_MODULES="${PROJECT_SOURCE_DIR}/.tools/node_modules")
target_link_libraries(sketchbone_test_support INTERFACE GTest::gtest_main)

add_executable(core_tests
  core/bvh_test.cpp
  core/camera_test.cpp
  core/geometry_test.cpp
  core/files_test.cpp
  core/mesh_test.cpp
  core/shapes_test.cpp
)
target_compile_options(core_tests PRIVATE ${SKETCHBONE_WARNINGS})
# (the shared fixtures draw strokes with selection's projection)
target_link_libraries(core_tests PRIVATE sketchbone::selection sketchbone_test_support)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)

add_executable(selection_tests
  selection/geodesic_test.cpp
  selection/one_stroke_test.cpp
  selection/plane_cut_test.cpp
  selection/plane_dp_test.cpp
  selection/quality_test.cpp
  selection/section_turn_test.cpp
  selection/surface_stroke_test.cpp
  selection/two_stroke_test.cpp
)
target_compile_options(selection_tests PRIVATE ${SKETCHBONE_WARNINGS})
target_link_libraries(selection_tests PRIVATE sketchbone::selection sketchbone_test_support)
gtest_discover_tests(selection_tests DISCOVERY_TIMEOUT 60)

if(SKETCHBONE_BUILD_BENCHMARKS)
  find_package(benchmark 1.7 REQUIRED CONFIG)
  add_executable(bench_selection bench/bench_selection.cpp)
  target_compile_options(bench_selection PRIVATE ${SKETCHBONE_WARNINGS})
  target_include_directories(bench_selection PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(bench_selection PRIVATE SKETCHBONE_SHARED_DATA_DEFAULT="${SKETCHBONE_SHARED_DATA}")
  target_link_libraries(bench_selection PRIVATE sketchbone::selection GTest::gtest benchmark::benchmark_main)
  add_executable(bench_deform bench/bench_deform.cpp)
  target_compile_options(bench_deform PRIVATE ${SKETCHBONE_WARNINGS})
  target_include_directories(bench_deform PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(bench_deform PRIVATE SKETCHBONE_SHARED_DATA_DEFAULT="${SKETCHBONE_SHARED_DATA}")
  target_link_libraries(bench_deform PRIVATE sketchbone::session GTest::gtest benchmark::benchmark_main)
  add_executable(bench_chains bench/bench_chains.cpp)
  target_compile_options(bench_chains PRIVATE ${SKETCHBONE_WARNINGS})
  target_include_directories(bench_chains PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(bench_chains PRIVATE SKETCHBONE_SHARED_DATA_DEFAULT="${SKETCHBONE_SHARED_DATA}")
  target_link_libraries(bench_chains PRIVATE sketchbone::session GTest::gtest benchmark::benchmark_main)
  add_executable(bench_load bench/bench_load.cpp)
  target_compile_options(bench_load PRIVATE ${SKETCHBONE_WARNINGS})
  target_link_libraries(bench_load PRIVATE sketchbone::session OpenMeshCore benchmark::benchmark_main)
  # With the program's operator new (huge pages for large blocks), and bench_load_plain_new
  # without it, for the comparison.
  if(NOT SKETCHBONE_SANITIZE)
    target_link_libraries(bench_load PRIVATE sketchbone::huge_pages)
  endif()
  add_executable(bench_load_plain_new bench/bench_load.cpp)
  target_compile_options(bench_load_plain_new PRIVATE ${SKETCHBONE_WARNINGS})
  target_link_libraries(bench_load_plain_new PRIVATE sketchbone::session OpenMeshCore benchmark::benchmark_main)
  add_executable(bench_viewer bench/bench_viewer.cpp)
  target_compile_options(bench_viewer PRIVATE ${SKETCHBONE_WARNINGS})
  target_include_directories(bench_viewer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(bench_viewer PRIVATE SKETCHBONE_SHARED_DATA_DEFAULT="${SKETCHBONE_SHARED_DATA}")
  target_link_libraries(bench_viewer PRIVATE sketchbone::app GTest::gtest benchmark::benchmark_main)
endif()

add_executable(skeleton_tests skeleton/joints_test.cpp)
target_compile_options(skeleton_tests PRIVATE ${SKETCHBONE_WARNINGS})
target_link_libraries(skeleton_tests PRIVATE sketchbone::skeleton sketchbone_test_support)
gtest_discover_tests(skeleton_tests DISCOVERY_TIMEOUT 60)

add_executable(deform_tests deform/cut_cylinders_test.cpp deform/intersections_test.cpp
  deform/meet_test.cpp deform/silhouette_test.cpp
  deform/pose_costs_test.cpp deform/pose_test.cpp deform/resolve_test.cpp
  deform/skeleton_tree_test.cpp)
target_compile_options(deform_tests PRIVATE ${SKETCHBONE_WARNINGS})
# resolve_test drives its scenes through a Session; pose_costs_test checks deform's private
# residuals with Ceres's gradient checker.
target_link_libraries(deform_tests PRIVATE sketchbone::session nlohmann_json::nlohmann_json
  TinyGLTF::TinyGLTF Ceres::ceres sketchbone_test_support)
gtest_discover_tests(deform_tests DISCOVERY_TIMEOUT 60)

# The self-intersection test judged by CGAL's exact-predicate kernel (libcgal-dev, which
# ./run.sh installs): only a judge, never linked into sketchbone itself.
find_package(CGAL 5.5 CONFIG QUIET)
if(CGAL_FOUND)
  add_executable(cgal_judge_tests deform/exact_intersections_test.cpp)
  target_compile_options(cgal_judge_tests PRIVATE ${SKETCHBONE_WARNINGS})
  target_link_libraries(cgal_judge_tests PRIVATE sketchbone::deform CGAL::CGAL
    sketchbone_test_support)
  gtest_discover_tests(cgal_judge_tests DISCOVERY_TIMEOUT 60)
  # The contact cases' held-out judge: CGAL's pairs of the meshes the cases write.
  add_executable(cgal_pairs contact/cgal_pairs.cpp)
  target_compile_options(cgal_pairs PRIVATE ${SKETCHBONE_WARNINGS})
  target_link_libraries(cgal_pairs PRIVATE CGAL::CGAL)
else()
  message(STATUS "CGAL not found: the exact-intersection judge tests are not built")
endif()

add_executable(session_tests session/chains_test.cpp session/codec_test.cpp session/run_test.cpp)
target_compile_options(session_tests PRIVATE ${SKETCHBONE_WARNINGS})
target_link_libraries(session_tests PRIVATE sketchbone::session nlohmann_json::nlohmann_json
  TinyGLTF::TinyGLTF sketchbone_test_support)
target_compile_definitions(session_tests PRIVATE
  SKETCHBONE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  SKETCHBONE_SESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/session/sessions")
gtest_discover_tests(session_tests DISCOVERY_TIMEOUT 60)

add_executable(e2e_tests e2e/examples_test.cpp)
target_compile_options(e2e_tests PRIVATE ${SKETCHBONE_WARNINGS})
target_compile_definitions(e2e_tests PRIVATE
  SKETCHBONE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
  SKETCHBONE_BINARY="$<TARGET_FILE:sketchbone>")
target_link_libraries(e2e_tests PRIVATE sketchbone::selection nlohmann_json::nlohmann_json sketchbone_test_support)
add_dependencies(e2e_tests sketchbone)
gtest_discover_tests(e2e_tests DISCOVERY_TIMEOUT 60)

# The bad-input corpus: the real program on a few hundred hostile inputs, each bounded in
# time and memory, with the file system around it watched (tests/hostile/corpus.py).
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter)
set(SKETCHBONE_CORPUS_FLAGS)
if(SKETCHBONE_SANITIZE)
  list(APPEND SKETCHBONE_CORPUS_FLAGS --sanitized
       --lsan-suppressions ${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/lsan.supp)
endif()
add_test(NAME hostile_input_corpus
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/hostile/corpus.py
          --binary $<TARGET_FILE:sketchbone> --jobs 2 ${SKETCHBONE_CORPUS_FLAGS})
set_tests_properties(hostile_input_corpus PROPERTIES TIMEOUT 1200)

# The limb corpus (tests/corpus): limbs of ../shared/data's meshes no example tunes, picked,
# selected with two strokes and with one, and posed from two views, as a new user does;
# at least 24 must succeed in each part, and every failure must be a code. Skipped without
# the data.
add_test(NAME limb_corpus
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/corpus/run_corpus.py
          --binary $<TARGET_FILE:sketchbone> --along $<TARGET_FILE:along_stroke>
          --data ${SKETCHBONE_SHARED_DATA} --jobs 2 --need 24)
set_tests_properties(limb_corpus PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)

# Issue 17's contact cases through the real program (tests/contact/run_contacts.py): what
# resolving promises today holds on each (never more pairs after, no torn skin, nothing
# moved without a pair). Skipped (77) without ../shared/data.
# CGAL's pairs of the same files (cgal_pairs, where CGAL is found) must agree.
set(SKETCHBONE_CONTACT_JUDGE)
if(TARGET cgal_pairs)
  set(SKETCHBONE_CONTACT_JUDGE --judge $<TARGET_FILE:cgal_pairs>)
endif()
add_test(NAME contact_cases
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/contact/run_contacts.py
          --binary $<TARGET_FILE:sketchbone> --along $<TARGET_FILE:along_stroke>
          --data ${SKETCHBONE_SHARED_DATA} ${SKETCHBONE_CONTACT_JUDGE} --check)
set_tests_properties(contact_cases PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
# The same, with the sides of each contact brought to meet (the resolve option `meet`): it
# keeps every promise too.
add_test(NAME contact_cases_meet
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/contact/run_contacts.py
          --binary $<TARGET_FILE:sketchbone> --along $<TARGET_FILE:along_stroke>
          --data ${SKETCHBONE_SHARED_DATA} ${SKETCHBONE_CONTACT_JUDGE} --meet --check)
set_tests_properties(contact_cases_meet PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
# Bends nobody tuned for (run_contacts.py --variants) that resolving ends, by both judges,
# with the skin whole and no face turned over near the contact: the armadillo's hip at 40°
# with its knee at 120° and the elephant's knee at 100° (a pose the fit freed that makes
# more pairs by the exact test is not kept), the human_man's elbow at 135°, and the
# creature's knee at 120° with its ankle at 60° (the pose stage tried again with the
# deform's twist weight, where the first resolve left pairs).
add_test(NAME contact_variants
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/contact/run_contacts.py
          --binary $<TARGET_FILE:sketchbone> --along $<TARGET_FILE:along_stroke>
          --data ${SKETCHBONE_SHARED_DATA} ${SKETCHBONE_CONTACT_JUDGE} --variants
          --only "armadillo hip 40" --only "elephant knee bent 100"
          --only "human_man elbow bent 135" --only "creature knee 120" --resolved)
set_tests_properties(contact_variants PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
# The human_man's leg swung 25° across the other (a helper's try): not resolved, but never
# left worse than it came. The pushes had torn the other leg's knee, off the limb, which the
# damage count missed; run_contacts.py counts the torn edges of the whole mesh on the files.
add_test(NAME contact_variants_check
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/contact/run_contacts.py
          --binary $<TARGET_FILE:sketchbone> --along $<TARGET_FILE:along_stroke>
          --data ${SKETCHBONE_SHARED_DATA} ${SKETCHBONE_CONTACT_JUDGE} --variants
          --only "human_man leg swung 25" --check)
set_tests_properties(contact_variants_check PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
# The armadillo's knee bent 120° and 140° at 117k faces, the hand_closed finger and the
# human_man's elbow bent 150° at 100k (the meshes split at their edges' midpoints; the
# elbow within the silhouette budget, its pose stage's fit weighing a turn about a bone
# four times a deform's): resolved, by both judges, with the skin
# whole and no face turned over near the contact (the pleats the press leaves at the side
# of the knee smoothed out, the faces a push turns over turned back, those whose turning
# back folds the skin into pleats turned back with the pleats smoothed); and the
# armadillo's knee at 130° at 117k (a variant: the faces the press turned over turned back
# with the pleats smoothed before the pushes). The sanitizer build leaves them to the
# normal one: the same code as contact_cases runs there, on meshes a tenth the size.
if(NOT SKETCHBONE_SANITIZE)
  add_test(NAME contact_100k
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/contact/run_contacts.py
            --binary $<TARGET_FILE:sketchbone> --along $<TARGET_FILE:along_stroke>
            --data ${SKETCHBONE_SHARED_DATA} ${SKETCHBONE_CONTACT_JUDGE} --faces 100000
            --only "armadillo knee bent 1" --only "hand_closed" --only "human_man elbow bent 150"
            --resolved)
  set_tests_properties(contact_100k PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
  add_test(NAME contact_variants_100k
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/contact/run_contacts.py
            --binary $<TARGET_FILE:sketchbone> --along $<TARGET_FILE:along_stroke>
            --data ${SKETCHBONE_SHARED_DATA} ${SKETCHBONE_CONTACT_JUDGE} --faces 100000
            --variants --only "armadillo knee bent 130" --resolved)
  set_tests_properties(contact_variants_100k PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
endif()

# Every glTF the examples export, checked by the Khronos validator (npm's gltf-validator,
# which ./run.sh test installs into .tools/): no error, no warning. Skipped without node
# or the validator. The sanitizer build leaves it to the normal one (the same files).
if(SKETCHBONE_NODE AND NOT SKETCHBONE_SANITIZE)
  add_test(NAME gltf_validator
    COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/gltf/validate_examples.py
            $<TARGET_FILE:sketchbone> ${SKETCHBONE_NODE} ${PROJECT_SOURCE_DIR}/.tools/node_modules
            ${PROJECT_SOURCE_DIR}/examples ${SKETCHBONE_SHARED_DATA})
  set_tests_properties(gltf_validator PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()
# The Python module (tests/python, pytest): the demo through it gives run's mesh, its
# arrays, undo and redo, errors with their codes, the GIL released during heavy work.
if(SKETCHBONE_BUILD_PYTHON)
  add_test(NAME python_module
    COMMAND Python3::Interpreter -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:sketchbone_python>;SKETCHBONE_BINARY=$<TARGET_FILE:sketchbone>;SKETCHBONE_EXAMPLES=${PROJECT_SOURCE_DIR}/examples;SKETCHBONE_NODE=${SKETCHBONE_NODE};SKETCHBONE_VALIDATE=${CMAKE_CURRENT_SOURCE_DIR}/gltf/validate.js;SKETCHBONE_NODE_MODULES=${PROJECT_SOURCE_DIR}/.tools/node_modules"
    SKIP_REGULAR_EXPRESSION "No module named pytest")
  # The session format's JSON Schema against sketchbone's own reader (tests/schema).
  add_test(NAME session_schema
    COMMAND Python3::Interpreter -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/schema)
  set_tests_properties(session_schema PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:sketchbone_python>;SKETCHBONE_EXAMPLES=${PROJECT_SOURCE_DIR}/examples;SKETCHBONE_SCHEMA=${PROJECT_SOURCE_DIR}/session/session.schema.json;SKETCHBONE_SEEDS=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/session"
    SKIP_REGULAR_EXPRESSION "No module named (pytest|jsonschema)")
endif()
# The CMake package as another project uses it (tests/package): installed into a fresh
# prefix, a consumer configured and built against it, the example it builds run. Not in the
# sanitizer build, whose libraries a plain consumer cannot link.
if(SKETCHBONE_INSTALL AND NOT SKETCHBONE_SANITIZE)
  add_test(NAME cmake_package
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package -DCXX=${CMAKE_CXX_COMPILER}
            -DGENERATOR=${CMAKE_GENERATOR} $<$<BOOL:${SKETCHBONE_BUILD_PYTHON}>:-DPYTHON=${Python3_EXECUTABLE}>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.cmake)
  set_tests_properties(cmake_package PROPERTIES TIMEOUT 600)
endif()
# Blender 3.4 imports a whole character's skeleton tree and plays it as sketchbone posed
# it (tests/gltf/blender_import.py); where Blender is installed.
find_program(SKETCHBONE_BLENDER blender)
if(SKETCHBONE_BLENDER AND NOT SKETCHBONE_SANITIZE)
  add_test(NAME blender_import
    COMMAND ${SKETCHBONE_BLENDER} -b --factory-startup --python-exit-code 1
            --python ${CMAKE_CURRENT_SOURCE_DIR}/gltf/blender_import.py --
            $<TARGET_FILE:sketchbone> ${PROJECT_SOURCE_DIR}/examples)
  set_tests_properties(blender_import PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  # The add-on (blender/sketchbone_blender.py) on the Python module: strokes drawn by
  # script through a scene camera select, rig and pose the demo's leg as `run` does, and
  # a resolved pose is a shape key (tests/blender/addon_test.py).
  if(SKETCHBONE_BUILD_PYTHON)
    add_test(NAME blender_addon
      COMMAND ${SKETCHBONE_BLENDER} -b --factory-startup --python-exit-code 1
              --python ${CMAKE_CURRENT_SOURCE_DIR}/blender/addon_test.py --
              $<TARGET_FILE_DIR:sketchbone_python> ${PROJECT_SOURCE_DIR}/blender
              $<TARGET_FILE:sketchbone> ${PROJECT_SOURCE_DIR}/examples)
    set_tests_properties(blender_addon PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  endif()
endif()

# The table of every one-stroke optimiser (README); on small meshes it is also a test of
# the goals that dynamic programming with the default weights must meet.
add_executable(method_table table/method_table.cpp)
target_compile_options(method_table PRIVATE ${SKETCHBONE_WARNINGS})
target_include_directories(method_table PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(method_table PRIVATE sketchbone::selection CLI11::CLI11)
# The sanitizer build leaves it out to keep CI within its time (under AddressSanitizer it
# takes 3 to 9 minutes); what it runs is covered there by the smaller tests of the same
# code (every optimiser on a cylinder, the star, the cone).
if(NOT SKETCHBONE_SANITIZE)
  add_test(NAME method_table_goals COMMAND method_table --scale 0.35 --check)
endif()

# The renderer, headless (EGL, Mesa's software OpenGL).
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
add_executable(viewer_tests viewer/agreement_test.cpp viewer/render_test.cpp viewer/app_test.cpp
  viewer/progress_line_test.cpp)
target_compile_options(viewer_tests PRIVATE ${SKETCHBONE_WARNINGS})
target_link_libraries(viewer_tests PRIVATE sketchbone::app
  PkgConfig::STB sketchbone_test_support)
target_compile_definitions(viewer_tests PRIVATE SKETCHBONE_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
gtest_discover_tests(viewer_tests DISCOVERY_TIMEOUT 60)

# The real viewer under Xvfb, driven by recorded input events.
add_executable(viewer_replay_tests viewer/replay_test.cpp)
target_compile_options(viewer_replay_tests PRIVATE ${SKETCHBONE_WARNINGS})
target_compile_definitions(viewer_replay_tests PRIVATE SKETCHBONE_BINARY="$<TARGET_FILE:sketchbone>")
target_link_libraries(viewer_replay_tests PRIVATE sketchbone::app
  PkgConfig::STB sketchbone_test_support)
add_dependencies(viewer_replay_tests sketchbone)
gtest_discover_tests(viewer_replay_tests DISCOVERY_TIMEOUT 60)

# libFuzzer targets (the sanitizer build, with Clang): the session reader and replay, and
# each mesh reader. Each runs as a test for SKETCHBONE_FUZZ_SECONDS from the seeds in
# fuzz/corpus (and, for sessions, the examples); what it grows is kept in the build folder
# (tests/fuzz/README.md says how to merge it into the seeds). Any finding fails the test.
if(SKETCHBONE_FUZZ)
  set(fuzz_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  file(MAKE_DIRECTORY ${fuzz_dir}/artifacts ${fuzz_dir}/examples)
  file(GLOB example_sessions ${PROJECT_SOURCE_DIR}/examples/*.json)
  file(COPY ${example_sessions} DESTINATION ${fuzz_dir}/examples)
  set(fuzz_options -max_total_time=${SKETCHBONE_FUZZ_SECONDS} -timeout=25 -rss_limit_mb=4096
      -print_final_stats=1 -artifact_prefix=${fuzz_dir}/artifacts/)
  function(sketchbone_fuzz_target name dict)
    target_compile_options(${name} PRIVATE ${SKETCHBONE_WARNINGS})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    file(MAKE_DIRECTORY ${fuzz_dir}/${name})
    add_test(NAME ${name} COMMAND ${name} ${fuzz_options}
             -dict=${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${dict} ${fuzz_dir}/${name} ${ARGN})
    set_tests_properties(${name} PROPERTIES TIMEOUT 600
      ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitizer/lsan.supp")
  endfunction()
  foreach(format obj off ply stl)
    string(SUBSTRING ${format} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${format} 1 -1 rest)
    add_executable(fuzz_mesh_${format} fuzz/fuzz_mesh.cpp)
    target_compile_definitions(fuzz_mesh_${format} PRIVATE SKETCHBONE_FUZZ_FORMAT=k${first}${rest})
    target_link_libraries(fuzz_mesh_${format} PRIVATE sketchbone::selection)
    sketchbone_fuzz_target(fuzz_mesh_${format} mesh.dict
                           ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${format})
  endforeach()
  add_executable(fuzz_session fuzz/fuzz_session.cpp)
  target_link_libraries(fuzz_session PRIVATE sketchbone::session nlohmann_json::nlohmann_json)
  sketchbone_fuzz_target(fuzz_session session.dict
                         ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/session ${fuzz_dir}/examples)
endif()
