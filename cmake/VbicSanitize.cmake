# VBIC_SANITIZE: a comma-separated list of GCC/Clang sanitizers ("address,undefined") applied to
# every target vbic builds (libraries, apps, tests, tools). Third-party libraries stay as the
# system ships them; tools/sanitize.sh builds and tests this configuration in build-sanitize/.
set(VBIC_SANITIZE "" CACHE STRING "Sanitizers for vbic's own code, e.g. address,undefined (empty: none)")

if(VBIC_SANITIZE)
  string(REPLACE "," ";" _vbic_sanitizers "${VBIC_SANITIZE}")
  foreach(_s IN LISTS _vbic_sanitizers)
    if(NOT _s MATCHES "^(address|undefined|leak|thread|float-cast-overflow|float-divide-by-zero)$")
      message(FATAL_ERROR "VBIC_SANITIZE: unknown sanitizer '${_s}'; expected a comma-separated list of "
                          "address, undefined, leak, thread, float-cast-overflow, float-divide-by-zero")
    endif()
  endforeach()
  set(_vbic_fsanitize "${VBIC_SANITIZE}")
  # GCC's -fsanitize=undefined leaves out float-cast-overflow, and a NaN cast to a grid index is
  # exactly the bug class issue 14 found; add it whenever undefined is asked for.
  if("undefined" IN_LIST _vbic_sanitizers AND NOT "float-cast-overflow" IN_LIST _vbic_sanitizers)
    string(APPEND _vbic_fsanitize ",float-cast-overflow")
  endif()
  # Stop at the first report (a test fails instead of scrolling past it) and keep stacks readable.
  add_compile_options(-fsanitize=${_vbic_fsanitize} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${_vbic_fsanitize} -fno-sanitize-recover=all)
  message(STATUS "vbic: sanitizers ${_vbic_fsanitize}")

  # Mesa's EGL loads its DRI driver with dlopen and unloads it at eglTerminate while the driver's
  # static data still points at a 128-byte block; once the driver is unmapped, LeakSanitizer
  # reports that block as leaked from "<unknown module>". Tests run through a launcher that
  # preloads the driver, so it stays mapped and the block stays reachable: no suppression, and a
  # leak of vbic's own still fails. Only test programs get it (a preloaded ASan runtime in bash or
  # python would report their own exit-time leaks).
  if("address" IN_LIST _vbic_sanitizers)
    find_file(VBIC_MESA_DRI_DRIVER swrast_dri.so
              PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/dri /usr/lib/dri NO_DEFAULT_PATH)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE _vbic_asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(VBIC_MESA_DRI_DRIVER AND EXISTS "${_vbic_asan_runtime}")
      set(VBIC_TEST_LAUNCHER ${CMAKE_BINARY_DIR}/sanitize-launch)
      file(WRITE ${VBIC_TEST_LAUNCHER}
           "#!/bin/sh\n# Written by cmake/VbicSanitize.cmake: runs a test program with Mesa's driver kept loaded.\n"
           "LD_PRELOAD=\"${_vbic_asan_runtime}:${VBIC_MESA_DRI_DRIVER}\${LD_PRELOAD:+:\$LD_PRELOAD}\" exec \"\$@\"\n")
      file(CHMOD ${VBIC_TEST_LAUNCHER} PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ
           GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
      # add_test and gtest_discover_tests prefix every test program with it.
      set(CMAKE_CROSSCOMPILING_EMULATOR ${VBIC_TEST_LAUNCHER})
    endif()
  endif()
endif()
