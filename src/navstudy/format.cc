#include "navstudy/format.h"
