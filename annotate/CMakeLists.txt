# org_annotate: the browser labelling tool (served by cpp-httplib) and label helpers.
org_add_library(org_annotate PUBLIC_LIBS org_dataset org_core PRIVATE_LIBS PkgConfig::HTTPLIB)
