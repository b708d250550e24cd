# A feature-poor board: the mapping cannot start
, and the run must stop before flying at it.
description:"feature-poor board standing 1,2 m a