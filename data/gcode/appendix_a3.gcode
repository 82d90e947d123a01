G28 ; Home all axes
T6 ; Select Head 7 (tool slot 6)
G0 X250 Y250 Z10 ; Move to initial position
M660 H7 Z0 ; Set tool offset for Head 7

; First chip
G0 X250.0 Y250 Z0.5 ; Move to first chip position
G4 P500 ; Dwell for 500ms to simulate pickup
G0 Z10 ; Raise to safe height
G0 X200 Y200 ; Move to first placement position
G0 Z0.5 ; Lower for placement
G4 P500 ; Dwell for 500ms to simulate placement
G0 Z10 ; Raise to safe height

; Second chip
G0 X250.5 Y250 Z0.5 ; Move to second chip position
G4 P500 ; Dwell for 500ms to simulate pickup
G0 Z10 ; Raise to safe height
G0 X201 Y200 ; Move to second placement position
G0 Z0.5 ; Lower for placement
G4 P500 ; Dwell for 500ms to simulate placement
G0 Z10 ; Raise to safe height

; Third chip
G0 X251.0 Y250 Z0.5 ; Move to third chip position
G4 P500 ; Dwell for 500ms to simulate pickup
G0 Z10 ; Raise to safe height
G0 X202 Y200 ; Move to third placement position
G0 Z0.5 ; Lower for placement
G4 P500 ; Dwell for 500ms to simulate placement
G0 Z10 ; Raise to safe height

; Fourth chip
G0 X251.5 Y250 Z0.5 ; Move to fourth chip position
G4 P500 ; Dwell for 500ms to simulate pickup
G0 Z10 ; Raise to safe height
G0 X203 Y200 ; Move to fourth placement position
G0 Z0.5 ; Lower for placement
G4 P500 ; Dwell for 500ms to simulate placement
G0 Z10 ; Raise to safe height

; Fifth chip
G0 X252.0 Y250 Z0.5 ; Move to fifth chip position
G4 P500 ; Dwell for 500ms to simulate pickup
G0 Z10 ; Raise to safe height
G0 X204 Y200 ; Move to fifth placement position
G0 Z0.5 ; Lower for placement
G4 P500 ; Dwell for 500ms to simulate placement
G0 Z10 ; Raise to safe height

G28 ; Return to home position
