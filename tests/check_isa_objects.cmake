# ctest: the per-ISA objects of the chain pack (sim/chain_pack_avx*.cpp)
# define no global or weak symbol but their entry points. Anything else
# (an inline function, a template instantiated with double) could be picked
# by the linker for the whole program, and its AVX instructions would then
# run on a CPU without them.
# usage: cmake -DNM=<nm> -DOBJECTS=<list> -P check_isa_objects.cmake
set(checked 0)
foreach(obj IN LISTS OBJECTS)
  if(NOT obj MATCHES "chain_pack_avx")
    continue()
  endif()
  math(EXPR checked "${checked} + 1")
  execute_process(COMMAND ${NM} -C --defined-only ${obj} OUTPUT_VARIABLE syms RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${obj}")
  endif()
  string(REPLACE "\n" ";" lines "${syms}")
  foreach(line IN LISTS lines)
    # "address type name": lower-case types are local to the object
    if(line MATCHES "^[0-9a-fA-F]+ ([A-Zuvw]) (.*)$")
      set(type "${CMAKE_MATCH_1}")
      set(name "${CMAKE_MATCH_2}")
      if(NOT name MATCHES "^loopsim::pack_kernels_avx[0-9]+_[36](_rows)?\\(\\)$")
        message(FATAL_ERROR "${obj} exports ${name} (type ${type})")
      endif()
    endif()
  endforeach()
endforeach()
if(checked EQUAL 0)
  message(FATAL_ERROR "no chain_pack_avx object among the objects given")
endif()
message(STATUS "${checked} per-ISA objects export only their entry points")
