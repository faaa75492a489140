// The cdpr LCM types' fingerprints (cdpr::T::getHash()) and VERSION constants, pinned: a changed
// type makes old logs unreadable, so a change here is deliberate (bump the type's VERSION too).
    {"setpoint_t", {-8742910354584661098LL, 1}},
    {"drives_t", {-8785654459754506586LL, 1}},
    {"plant_t", {3897876680171583409LL, 1}},
    {"modal_t", {-4320462018000427921LL, 1}},
    {"plan_t", {3766249620995646121LL, 2}},
    {"event_t", {-2078594989002206564LL, 2}},
    {"bus_t", {-4032777538300774213LL, 2}},
    {"command_t", {4736742821444856879LL, 3}},
    {"nonce_t", {3379460110213099063LL, 2}},
