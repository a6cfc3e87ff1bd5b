# Run at every build (cmake -P): writes OUTPUT, a header with the git commit and dirty flag
# of the colearn source tree, rewriting it only when they change (so nothing recompiles
# otherwise). Outside a git checkout the commit is "unknown".
set(ENV{GIT_OPTIONAL_LOCKS} 0)
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse --verify -q HEAD
                OUTPUT_VARIABLE commit RESULT_VARIABLE rc OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
set(dirty 0)
if(NOT rc EQUAL 0)
  set(commit "unknown")
else()
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE status OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(status)
    set(dirty 1)
  endif()
endif()
file(WRITE "${OUTPUT}.tmp"
     "// Generated at build time by cmake/BuildInfo.cmake: do not edit.\n"
     "#pragma once\n"
     "#define COLEARN_SOURCE_COMMIT \"${commit}\"\n"
     "#define COLEARN_SOURCE_DIRTY ${dirty}\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different "${OUTPUT}.tmp" "${OUTPUT}")
file(REMOVE "${OUTPUT}.tmp")
