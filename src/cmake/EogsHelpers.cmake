# Helpers shared by every eogs target: warnings, sanitizers, module and test creation.

add_library(eogs_warnings INTERFACE)
target_compile_options(eogs_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual
  $<$<BOOL:${EOGS_WERROR}>:-Werror>
  # GCC 12 reports a false "may be used uninitialized" inside Eigen's AVX-512 reductions
  # (_mm512_extractf64x4_pd on _mm256_undefined_pd) whenever -march=native enables AVX-512:
  # the warning is in the compiler's own intrinsics header, not in our code. Portable builds
  # (EOGS_NATIVE=OFF) keep the warning.
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<BOOL:${EOGS_NATIVE}>>:-Wno-maybe-uninitialized>)

add_library(eogs_flags INTERFACE)
if(EOGS_NATIVE)
  target_compile_options(eogs_flags INTERFACE -march=native)
endif()
if(EOGS_ENABLE_ASAN)
  target_compile_options(eogs_flags INTERFACE -fsanitize=address -fno-omit-frame-pointer)
  target_link_options(eogs_flags INTERFACE -fsanitize=address)
endif()
if(EOGS_ENABLE_UBSAN)
  target_compile_options(eogs_flags INTERFACE -fsanitize=undefined)
  target_link_options(eogs_flags INTERFACE -fsanitize=undefined)
endif()

# eogs_add_module(NAME camera SRCS a.cc b.cc PUBLIC eogs_util Eigen3::Eigen PRIVATE PROJ::proj)
# creates the static library eogs_<NAME>; includes are rooted at src/ ("camera/rpc_model.h").
function(eogs_add_module)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;PUBLIC;PRIVATE" ${ARGN})
  add_library(eogs_${ARG_NAME} STATIC ${ARG_SRCS})
  target_include_directories(eogs_${ARG_NAME} PUBLIC
    ${PROJECT_SOURCE_DIR}/src ${PROJECT_BINARY_DIR}/src)
  target_link_libraries(eogs_${ARG_NAME}
    PUBLIC ${ARG_PUBLIC} eogs_flags
    PRIVATE ${ARG_PRIVATE} eogs_warnings)
endfunction()

# eogs_add_test(MODULE camera SRCS rpc_model_test.cc LIBS eogs_camera)
# creates eogs_<MODULE>_test; each TEST is a CTest test "unit/<MODULE>/<Suite.Name>", label unit.
function(eogs_add_test)
  cmake_parse_arguments(ARG "" "MODULE;LABEL" "SRCS;LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  set(target eogs_${ARG_MODULE}_test)
  add_executable(${target} ${ARG_SRCS})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} eogs_test_support GTest::gtest GTest::gmock
                                          GTest::gtest_main eogs_warnings)
  gtest_discover_tests(${target}
    TEST_PREFIX "${ARG_LABEL}/${ARG_MODULE}/"
    PROPERTIES LABELS ${ARG_LABEL}
    DISCOVERY_MODE PRE_TEST
    DISCOVERY_TIMEOUT 60)
endfunction()
