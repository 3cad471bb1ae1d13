#include "latticeskin/common/version.h"

namespace latticeskin {

Version version() {
    return {LATTICESKIN_VERSION_MAJOR, LATTICESKIN_VERSION_MINOR, LATTICESKIN_VERSION_PATCH};
}

const char* version_string() {
    return LATTICESKIN_VERSION_STRING;
}

}  // namespace latticeskin
