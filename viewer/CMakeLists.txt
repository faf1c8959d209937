# The browser viewer's and the run report's scripts: viewer/src/main.js bundled with three.js,
# viewer/src/report.js with Chart.js (npm, pinned by
# package-lock.json) into one file that `dextrack view` inlines into a self-contained HTML page.
# npm and esbuild run at build time only; the page needs no network.
find_program(DEXTRACK_NPM npm REQUIRED)
set(DEXTRACK_VIEWER_WORK ${CMAKE_BINARY_DIR}/viewer)
set(DEXTRACK_VIEWER_JS ${CMAKE_BINARY_DIR}/share/dextrack/viewer.js)
set(DEXTRACK_REPORT_JS ${CMAKE_BINARY_DIR}/share/dextrack/report.js)
add_custom_command(
  OUTPUT ${DEXTRACK_VIEWER_WORK}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E make_directory ${DEXTRACK_VIEWER_WORK}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
          ${DEXTRACK_VIEWER_WORK}/
  COMMAND ${DEXTRACK_NPM} ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${DEXTRACK_VIEWER_WORK}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
  COMMENT "viewer: npm ci (three.js, esbuild)")
add_custom_command(
  OUTPUT ${DEXTRACK_VIEWER_JS}
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${DEXTRACK_VIEWER_WORK}/node_modules
          ${DEXTRACK_VIEWER_WORK}/node_modules/.bin/esbuild ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js --bundle
          --format=iife --minify --log-level=warning --outfile=${DEXTRACK_VIEWER_JS}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/main.js ${DEXTRACK_VIEWER_WORK}/node_modules/.package-lock.json
  COMMENT "viewer: bundling viewer.js")
add_custom_command(
  OUTPUT ${DEXTRACK_REPORT_JS}
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${DEXTRACK_VIEWER_WORK}/node_modules
          ${DEXTRACK_VIEWER_WORK}/node_modules/.bin/esbuild ${CMAKE_CURRENT_SOURCE_DIR}/src/report.js --bundle
          --format=iife --minify --log-level=warning --outfile=${DEXTRACK_REPORT_JS}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/report.js ${DEXTRACK_VIEWER_WORK}/node_modules/.package-lock.json
  COMMENT "viewer: bundling report.js")
add_custom_target(viewer_bundle ALL DEPENDS ${DEXTRACK_VIEWER_JS} ${DEXTRACK_REPORT_JS})
install(FILES ${DEXTRACK_VIEWER_JS} ${DEXTRACK_REPORT_JS} DESTINATION share/dextrack)
add_dependencies(dextrack viewer_bundle)  # `dextrack view` and every report inline these
