#pragma once

// The participant display's colours. High contrast on a near-black background; the parts the
// tests find by colour (cart, bob, goal marker) have colours nothing else in the scene uses.

#include "hsc/ui/image.hpp"

namespace hsc::ui::palette {

inline constexpr Bgr kBackground{18, 18, 18};
inline constexpr Bgr kTrack{235, 235, 235};
inline constexpr Bgr kTrackEnd{255, 255, 255};
inline constexpr Bgr kCart{230, 150, 30};  ///< Blue.
inline constexpr Bgr kRod{210, 210, 210};
inline constexpr Bgr kBob{20, 180, 255};  ///< Orange.
inline constexpr Bgr kGoal{70, 110, 70};  ///< Faint green ring.
inline constexpr Bgr kText{255, 255, 255};
inline constexpr Bgr kTextDim{170, 170, 170};
inline constexpr Bgr kClockBar{120, 200, 120};
/// The mouse arm's spring from the cart to the hand (the pointer), and the hand. Magenta.
inline constexpr Bgr kSpring{220, 60, 220};

}  // namespace hsc::ui::palette
