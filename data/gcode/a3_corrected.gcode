; gam gcode pick-place: 5 chips of a 5 x 1 wafer (chip r0c0 at X250 Y250, pitch 5.5 x 5.5 mm)
; onto a 5 x 1 grid from X200 Y200, pitch 5.5 mm; machine hyrel, head 6
; emulate: gam emulate FILE --wafer 250,250,5,1
T6 ; select head 6
M660 H6 Z0 ; tool offset of head 6
G28 ; home
G0 Z10 ; lift to the travel height
; chip 1
G0 X250 Y250
G0 Z0.5
G4 P500
G0 Z10
G0 X200 Y200
G0 Z0.5
G4 P500
G0 Z10
; chip 2
G0 X255.5 Y250
G0 Z0.5
G4 P500
G0 Z10
G0 X205.5 Y200
G0 Z0.5
G4 P500
G0 Z10
; chip 3
G0 X261 Y250
G0 Z0.5
G4 P500
G0 Z10
G0 X211 Y200
G0 Z0.5
G4 P500
G0 Z10
; chip 4
G0 X266.5 Y250
G0 Z0.5
G4 P500
G0 Z10
G0 X216.5 Y200
G0 Z0.5
G4 P500
G0 Z10
; chip 5
G0 X272 Y250
G0 Z0.5
G4 P500
G0 Z10
G0 X222 Y200
G0 Z0.5
G4 P500
G0 Z10
G28 ; home
M2
