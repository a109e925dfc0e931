// trident-gui: the clinical application.
#include "app.hpp"

int main(int argc, char** argv) { return trident::gui::runApp(argc, argv); }
