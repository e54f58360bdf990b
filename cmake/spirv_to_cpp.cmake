# cmake -DINPUT=x.spv -DOUTPUT=x.spv.cpp -DNAME=x -P spirv_to_cpp.cmake: writes the bytes as a C++ array.
file(READ ${INPUT} hex HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" bytes "${bytes}")
file(WRITE ${OUTPUT} "#include <cstddef>\nnamespace rs::embedded {\nalignas(4) extern const unsigned char spirv_${NAME}[] = {\n${bytes}\n};\nextern const std::size_t spirv_${NAME}_size = sizeof(spirv_${NAME});\n}\n")
