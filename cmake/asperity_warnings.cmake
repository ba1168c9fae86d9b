# asperity_set_warnings(target): the project's warning set, on the target only
# (never through global CMAKE_CXX_FLAGS), with -Werror when ASPERITY_WERROR is on.
function(asperity_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(ASPERITY_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
