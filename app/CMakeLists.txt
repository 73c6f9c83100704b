# granbend-gui: the headless command line now; the Qt6 GUI joins it later.
