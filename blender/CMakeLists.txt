# The Blender add-on (blender/molten_blender) packaged as an installable zip with the Python module
# inside, and its headless test in Blender 3.4 (Cycles CPU render of a 20-frame bake).
if(NOT TARGET molten_python)
  return()
endif()
set(MOLTEN_ADDON_ZIP ${PROJECT_BINARY_DIR}/molten_blender.zip)
set(MOLTEN_ADDON_PLUGIN "none")  # the OpenVDB plug-in travels next to the module (src/vdb/vdb_plugin.h)
if(TARGET molten_vdb_plugin)
  set(MOLTEN_ADDON_PLUGIN $<TARGET_FILE:molten_vdb_plugin>)
endif()
add_custom_target(blender_addon ALL
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/package_blender_addon.sh $<TARGET_FILE:molten_python> ${MOLTEN_ADDON_ZIP} ${MOLTEN_ADDON_PLUGIN}
  # The thermal presets the add-on lists (and points the engine at) travel inside the zip.
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/zip_materials.py ${MOLTEN_ADDON_ZIP} ${PROJECT_SOURCE_DIR}/materials
  DEPENDS molten_python
  COMMENT "Packaging the Blender add-on into ${MOLTEN_ADDON_ZIP}")

if(MOLTEN_BUILD_TESTS AND MOLTEN_BLENDER_TESTS)
  find_program(BLENDER_EXECUTABLE blender)
  if(BLENDER_EXECUTABLE)
    add_test(NAME blender.addon_bake_render
             COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                     --python ${PROJECT_SOURCE_DIR}/tests/blender/test_addon.py -- ${MOLTEN_ADDON_ZIP}
                     ${CMAKE_CURRENT_BINARY_DIR}/addon_test)
    add_test(NAME blender.shot_playback
             COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                     --python ${PROJECT_SOURCE_DIR}/tests/blender/test_playback.py -- ${MOLTEN_ADDON_ZIP}
                     ${CMAKE_CURRENT_BINARY_DIR}/playback_test)
    set_tests_properties(blender.shot_playback PROPERTIES LABELS blender TIMEOUT 300
      ENVIRONMENT "BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/playback_test_scripts/scripts")
    add_test(NAME blender.properties_documented
             COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup --python-exit-code 1
                     --python ${PROJECT_SOURCE_DIR}/tests/blender/test_docs.py -- ${MOLTEN_ADDON_ZIP}
                     ${PROJECT_SOURCE_DIR}/docs/blender.md)
    set_tests_properties(blender.properties_documented PROPERTIES LABELS blender TIMEOUT 120
      ENVIRONMENT "BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/docs_test/scripts")
    find_program(XVFB_RUN xvfb-run)
    if(XVFB_RUN)
      # The interactive path: the modal Bake operator in a real window, its progress and Cancel.
      add_test(NAME blender.addon_modal_bake_ui
               COMMAND ${XVFB_RUN} -a -s "-screen 0 800x600x24" ${BLENDER_EXECUTABLE} --factory-startup
                       --python-exit-code 1 --python ${PROJECT_SOURCE_DIR}/tests/blender/test_addon_ui.py --
                       ${MOLTEN_ADDON_ZIP} ${CMAKE_CURRENT_BINARY_DIR}/addon_ui_test)
      set_tests_properties(blender.addon_modal_bake_ui PROPERTIES LABELS blender TIMEOUT 300
        ENVIRONMENT "BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/addon_ui_test/scripts")
    else()
      add_test(NAME blender.addon_modal_bake_ui COMMAND ${CMAKE_COMMAND} -E echo
               "xvfb-run not found: run scripts/setup.sh or configure with -DMOLTEN_BLENDER_TESTS=OFF")
      set_tests_properties(blender.addon_modal_bake_ui PROPERTIES WILL_FAIL ON LABELS blender)
    endif()
  else()
    # CI installs Blender (scripts/setup.sh); a build without it fails here rather than skipping.
    foreach(name addon_bake_render shot_playback properties_documented)
      add_test(NAME blender.${name} COMMAND ${CMAKE_COMMAND} -E echo
               "blender not found: run scripts/setup.sh or configure with -DMOLTEN_BLENDER_TESTS=OFF")
      set_tests_properties(blender.${name} PROPERTIES WILL_FAIL ON LABELS blender)
    endforeach()
  endif()
  # The add-on installs into a scripts folder inside the build tree, not the user's Blender config.
  set_tests_properties(blender.addon_bake_render PROPERTIES LABELS blender TIMEOUT 300
    ENVIRONMENT "BLENDER_USER_SCRIPTS=${CMAKE_CURRENT_BINARY_DIR}/addon_test/scripts")
endif()
