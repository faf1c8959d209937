# Writes dextrack_version.hpp: the project version and, built from a git checkout, its commit.
# Rewritten only when the text changes, so a build at the same commit recompiles nothing.
find_package(Git QUIET)
set(commit "")
if(GIT_FOUND AND EXISTS "${SOURCE_DIR}/.git")
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" describe --always --dirty --abbrev=12
                  OUTPUT_VARIABLE commit OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
set(text "#pragma once\n#define DEXTRACK_VERSION \"${VERSION}\"\n#define DEXTRACK_COMMIT \"${commit}\"\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
