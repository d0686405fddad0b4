// Where odem finds what it ships beside its binary, with no source path compiled in: the folder
// of the running executable, and the Python tools, installed in <prefix>/share/odem/python
// beside <prefix>/bin/odem (cmake --install), or copied to <build>/share/odem/python beside
// <build>/odem by the build; $ODEM_PYTHON_DIR first where set.
#pragma once
#include <string>

namespace odem {

// The folder of the running executable ("" if /proc/self/exe cannot be read).
std::string executable_folder();

// The path of the Python tool `name` (e.g. "crater_figures.py"); throws OutputError naming the
// folders looked in when it is in none of them.
std::string python_tool(const std::string& name);

}  // namespace odem
