# docs/architecture.md's rule: nlohmann::json is used only in io/ and above. The layers below
# (base, engine, perception, policies) and privileged/ beside io must not include it (the
# layering probes cannot test this: the header is on the system include path). Run by CTest:
#   cmake -DSOURCE=<source> -P this file
if(NOT DEFINED SOURCE)
  message(FATAL_ERROR "json_rule: -DSOURCE= is missing")
endif()
set(bad)
foreach(layer base engine perception policies privileged)
  file(GLOB files ${SOURCE}/${layer}/*.hpp ${SOURCE}/${layer}/*.cpp)
  foreach(f ${files})
    file(STRINGS ${f} hits REGEX "#include [<\"]nlohmann/")
    if(hits)
      file(RELATIVE_PATH rel ${SOURCE} ${f})
      list(APPEND bad ${rel})
    endif()
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "json_rule: nlohmann::json below io/ (docs/architecture.md): ${bad}")
endif()
message("json_rule ok")
