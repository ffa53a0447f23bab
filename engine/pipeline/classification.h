#pragma once

#include "engine/pipeline/contact_book.h"

namespace capstan::engine {

/// Algorithm 2's classification at the end of the search: a contact met
/// moving forward and one met moving backward within `pairing_m` of each
/// other in the horizontal plane are the two sides of one slot, bilateral
/// (j = 1, 2, then 3, 4 for a second slot); every other converged contact is
/// unilateral. Writes the classes into the records and the graph (with the
/// hook's thickness and width) and a "classified" event per contact.
void classifyContacts(const TickContext& ctx, double pairing_m, ContactBook& book, MotionPort& port);

}  // namespace capstan::engine
