#include "engine/env_config.h"
