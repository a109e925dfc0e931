# trident_sdk_add_plugin(<name> <sources>...)
# Builds <name>.so, the form the Trident loader expects: the file name equals the manifest name.
function(trident_sdk_add_plugin name)
    add_library(${name} MODULE ${ARGN})
    target_link_libraries(${name} PRIVATE Trident::sdk)
    set_target_properties(${name} PROPERTIES
        PREFIX ""
        CXX_VISIBILITY_PRESET hidden
        VISIBILITY_INLINES_HIDDEN ON)
endfunction()
