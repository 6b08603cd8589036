# expect: the graph names no library
# a graph with no library (e.g. a broken graph writer) must not pass as "nothing forbidden"
set(DSS_GRAPH_LIBRARIES "")
