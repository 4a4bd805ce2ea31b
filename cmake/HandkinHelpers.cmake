# handkin_add_library(NAME SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
#   One library per folder: target handkin_<NAME>, alias handkin::<NAME>, public headers in
#   <folder>/include, warnings on, exported with the package.
function(handkin_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(handkin_${name} ${ARG_SOURCES})
  add_library(handkin::${name} ALIAS handkin_${name})
  set_target_properties(handkin_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_compile_features(handkin_${name} PUBLIC cxx_std_20)
  target_include_directories(handkin_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(handkin_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  handkin_set_warnings(handkin_${name})
  install(TARGETS handkin_${name} EXPORT handkinTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

function(handkin_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  if(HANDKIN_SANITIZE)
    # Every UBSan finding aborts (no recovery), so a test with undefined behaviour fails.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined
      -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_link_options(${target} PUBLIC -fsanitize=address,undefined -fno-sanitize-recover=all)
    # Under __SANITIZE_ADDRESS__ Eigen switches to its own offset ("handmade") aligned malloc,
    # while the system Ceres, built without ASan, allocates and frees Eigen matrices with plain
    # malloc/free: a matrix resized in one and freed in the other is a bad free or a read before
    # the block. Keep the allocator Ceres uses (glibc and ASan malloc are 16-byte aligned on
    # x86-64; Eigen asserts it, and assertions are on in this build).
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
    # gcc's -Wmaybe-uninitialized misfires on Eigen's aliasing check with ASan at -O1.
    target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
  endif()
endfunction()

# handkin_add_test(NAME SOURCES ... DEPS ...)
#   One gtest executable, registered with gtest_discover_tests so that no test is built and
#   forgotten. Tests run with the source tree's root as HANDKIN_SOURCE_DIR and ../shared as
#   HANDKIN_SHARED_DIR (tests that need shared data skip when it is absent). Each test carries
#   its folder's name as a ctest label (`ctest -L calib` runs the calibration's tests).
function(handkin_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main GTest::gmock)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  target_compile_definitions(${name} PRIVATE
    HANDKIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HANDKIN_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    HANDKIN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  handkin_set_warnings(${name})
  get_filename_component(area ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${area})
endfunction()

# handkin_add_header_library(NAME [DEPS ...]): a folder whose library has no compiled sources
# (yet); keeps the target name stable for its dependents.
function(handkin_add_header_library name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_library(handkin_${name} INTERFACE)
  add_library(handkin::${name} ALIAS handkin_${name})
  set_target_properties(handkin_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(handkin_${name} INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(handkin_${name} INTERFACE ${ARG_DEPS})
  install(TARGETS handkin_${name} EXPORT handkinTargets)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()
