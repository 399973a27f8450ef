// Point-world plan report: static figures only.
"use strict";
armplanDraw(ARMPLAN.figures).then(() => { window.armplanReady = true; });
