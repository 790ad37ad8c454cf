// The version every output carries: project(VERSION) and the git commit of the sources that
// were built ("0.1.0+d7ad033", "-dirty" for uncommitted changes), refreshed at every build.
#pragma once

namespace roughgas {

const char* version();

}  // namespace roughgas
