#include "apps/cli.h"

int main(int argc, char** argv) { return budvln::apps::Main(argc, argv); }
