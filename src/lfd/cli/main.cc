#include "lfd/cli/commands.h"

int main(int argc, char** argv) { return lfd::cli::Run(argc, argv); }
