//! Path smoothing and tracking (`twinstar tracker`): key points, polar-polynomial corners and
//! a simulated robot. Not built yet; see the tracker issue.
