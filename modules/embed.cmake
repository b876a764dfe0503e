# Writes OUTPUT: a C++ source defining mrt::kModuleDefinitionsJson with the text of INPUT.
file(READ ${INPUT} MRT_JSON_TEXT)
file(WRITE ${OUTPUT} "// Generated from modules/modules.json; do not edit.\nnamespace mrt {\nextern const char* const kModuleDefinitionsJson;\nconst char* const kModuleDefinitionsJson = R\"mrtjson(${MRT_JSON_TEXT})mrtjson\";\n}\n")
