"""The version of these bindings: the library they load must be the same (checked at import).
CMakeLists.txt's project(VERSION) is the source; configuring checks that this agrees."""

__version__ = "0.1.0"
