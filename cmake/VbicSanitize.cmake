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
endif()
