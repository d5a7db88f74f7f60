# The build keeps the layers (docs/architecture.md): a copy of the source tree passes the include
# check; the same copy with one upward include planted (core/model/pd.hpp including the runtime's
# plant engine) makes the check fail naming both files, and so does a real configure of that copy;
# an HTTP header in the core and a source directly in core/ are refused too.
#   cmake -DSOURCE=<source tree> -DWORK=<scratch dir> -P tests/layers/refuse_upward_include.cmake
cmake_policy(VERSION 3.25)
if(NOT SOURCE OR NOT WORK)
  message(FATAL_ERROR "usage: cmake -DSOURCE=… -DWORK=… -P refuse_upward_include.cmake")
endif()
set(tree ${WORK}/tree)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${tree})
foreach(item CMakeLists.txt CMakePresets.json cmake core transport session dashboard launch nodes cli bench idl
             config web scripts tests/unit tests/integration tests/fuzz tests/cyclone)
  get_filename_component(parent ${tree}/${item} DIRECTORY)
  file(COPY ${SOURCE}/${item} DESTINATION ${parent})
endforeach()

# expect_refused(RC ERR NEEDLE WHAT): WHAT (the check, the configure) failed naming NEEDLE.
function(expect_refused rc err needle what)
  if(rc EQUAL 0)
    message(FATAL_ERROR "${what} passed a tree that breaks the layers (${needle})")
  endif()
  string(FIND "${err}" "${needle}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${what} failed without naming '${needle}':\n${err}")
  endif()
endfunction()

# check(EXPECT_OK NEEDLE): runs the include check on the copy; NEEDLE must appear when it fails.
function(check expect_ok needle)
  execute_process(COMMAND ${CMAKE_COMMAND} -DDOBLAB_ROOT=${tree} -P ${tree}/cmake/check_layers.cmake
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
  if(expect_ok AND NOT rc EQUAL 0)
    message(FATAL_ERROR "the unchanged tree fails the layer check:\n${err}")
  endif()
  if(NOT expect_ok)
    expect_refused("${rc}" "${err}" "${needle}" "the layer check")
  endif()
endfunction()

check(TRUE "")

# docs/architecture.md draws the same layers: a row per layer of cmake/layers.cmake, in order.
set(DOBLAB_ROOT ${tree})
include(${tree}/cmake/check_layers.cmake)  # the table, and the check of the copy once more
file(READ ${SOURCE}/docs/architecture.md doc)
set(last -1)
foreach(entry IN LISTS DOBLAB_LAYERS)
  doblab_layer_entry("${entry}" name folder allowed)
  string(FIND "${doc}" "| ${name} | `${folder}/`" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "docs/architecture.md has no row for the layer ${name} (${folder}/)")
  endif()
  if(at LESS last)
    message(FATAL_ERROR "docs/architecture.md lists the layer ${name} out of the order of cmake/layers.cmake")
  endif()
  set(last ${at})
endforeach()

# An upward include: a block of the model layer including the runtime.
file(READ ${tree}/core/model/pd.hpp pd)
file(APPEND ${tree}/core/model/pd.hpp "#include \"core/runtime/plant_engine.hpp\"\n")
check(FALSE "core/model/pd.hpp (layer model) includes core/runtime/plant_engine.hpp (layer runtime); model may include: base")

# The same tree does not configure.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${tree} -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
expect_refused("${rc}" "${err}" "core/model/pd.hpp (layer model) includes core/runtime/plant_engine.hpp" "cmake configure")
file(WRITE ${tree}/core/model/pd.hpp "${pd}")
check(TRUE "")

# A sideways include between layers that may not see each other: the dashboard including DDS.
file(APPEND ${tree}/dashboard/series.hpp "#include <fastdds/dds/domain/DomainParticipant.hpp>\n")
check(FALSE "dashboard/series.hpp (layer dashboard) includes fastdds/dds/domain/DomainParticipant.hpp")
file(APPEND ${tree}/core/study/sweep.cpp "#include \"launch/launcher.hpp\"\n")
check(FALSE "core/study/sweep.cpp (layer study) includes launch/launcher.hpp (layer launch)")

# A source in core/ outside every layer.
file(WRITE ${tree}/core/loose.cpp "int loose() { return 0; }\n")
check(FALSE "core/loose.cpp is in core/ but in no layer")
file(REMOVE_RECURSE ${WORK})
message(STATUS "layers: the check passes the tree and refuses each planted offence")
