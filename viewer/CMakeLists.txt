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
# One self-contained script per page: an entry in src/ bundled with what it imports.
function(dextrack_bundle entry output)
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${DEXTRACK_VIEWER_WORK}/node_modules
            ${DEXTRACK_VIEWER_WORK}/node_modules/.bin/esbuild ${CMAKE_CURRENT_SOURCE_DIR}/src/${entry} --bundle
            --format=iife --minify --log-level=warning --outfile=${output}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${entry} ${DEXTRACK_VIEWER_WORK}/node_modules/.package-lock.json
    COMMENT "viewer: bundling ${entry}")
endfunction()
dextrack_bundle(main.js ${DEXTRACK_VIEWER_JS})
dextrack_bundle(report.js ${DEXTRACK_REPORT_JS})
add_custom_target(viewer_bundle ALL DEPENDS ${DEXTRACK_VIEWER_JS} ${DEXTRACK_REPORT_JS})
install(FILES ${DEXTRACK_VIEWER_JS} ${DEXTRACK_REPORT_JS} DESTINATION share/dextrack)
add_dependencies(dextrack viewer_bundle)  # `dextrack view` and every report inline these
